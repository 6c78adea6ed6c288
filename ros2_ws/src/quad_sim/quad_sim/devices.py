"""The --device option of every command: a torch device this machine has, checked up front."""

import argparse

import torch


def check_device(text: str) -> str:
    """TEXT ('cpu', 'cuda', 'cuda:1') when this machine can run on it; ValueError in one line
    otherwise (an unknown device type, CUDA without a CUDA build or GPU, a GPU index past the
    last one)."""
    try:
        device = torch.device(text)
    except (RuntimeError, TypeError):
        raise ValueError(f"'{text}' is not a torch device (use cpu, cuda or cuda:N)") from None
    if device.type == "cuda":
        if not torch.cuda.is_available():
            raise ValueError(
                f"device '{text}': CUDA is not available on this machine "
                "(no CUDA build of torch, or no GPU); use --device cpu"
            )
        if device.index is not None and device.index >= torch.cuda.device_count():
            raise ValueError(
                f"device '{text}': this machine has {torch.cuda.device_count()} CUDA device(s)"
            )
    elif device.type != "cpu":
        raise ValueError(f"device '{text}': only cpu and cuda are supported")
    return text


def device_arg(text: str) -> str:
    """check_device as an argparse `type=`: a bad value is a usage error naming the option."""
    try:
        return check_device(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
