"""--device values are checked up front, in one line."""

import argparse

import pytest
import torch

from quad_sim.devices import check_device, device_arg


def test_cpu_is_accepted():
    assert check_device("cpu") == "cpu"


@pytest.mark.parametrize(
    "text,message",
    [
        ("banana", "is not a torch device"),
        ("mps", "only cpu and cuda"),
    ],
)
def test_bad_devices_are_refused_in_one_line(text, message):
    with pytest.raises(ValueError, match=message) as err:
        check_device(text)
    assert "\n" not in str(err.value)
    with pytest.raises(argparse.ArgumentTypeError, match=message):
        device_arg(text)


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has CUDA")
def test_cuda_without_cuda_is_refused():
    with pytest.raises(ValueError, match="CUDA is not available"):
        check_device("cuda")
