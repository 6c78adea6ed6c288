"""How the parity tests measure the distance between a kernel result and the oracle."""

import torch


def relative_error(actual: torch.Tensor, expected: torch.Tensor) -> float:
    """Normwise relative error max|a - e| / max(max|e|, 1) (1 guards fields that are ~0)."""
    actual, expected = actual.double(), expected.double()
    scale = max(float(expected.abs().max()), 1.0) if expected.numel() else 1.0
    return float((actual - expected).abs().max()) / scale if expected.numel() else 0.0
