"""A policy file that is not one is refused in one line, and loading never runs its code."""

from pathlib import Path

import pytest
import torch

from quad_rl.policy import load_policy


class _Payload:
    def __reduce__(self):
        import pathlib

        return (pathlib.Path.touch, (pathlib.Path(__file__).parent / "policy_pwned",))


def test_a_policy_file_holding_code_is_refused_without_running_it(tmp_path):
    path = tmp_path / "evil.pt"
    torch.save({"format": "quad_rl.policy", "payload": _Payload()}, path)
    with pytest.raises(ValueError, match="holds objects other than tensors") as err:
        load_policy(path)
    message = str(err.value)
    assert str(path) in message and "\n" not in message
    assert "weights_only" not in message and "two options" not in message  # no torch advice
    assert not (Path(__file__).parent / "policy_pwned").exists()


def test_a_damaged_policy_file_is_named(tmp_path):
    path = tmp_path / "cut.pt"
    path.write_bytes(b"PK\x03\x04 not a zip")
    with pytest.raises(ValueError, match=f"'{path}' is not a readable policy file"):
        load_policy(path)
