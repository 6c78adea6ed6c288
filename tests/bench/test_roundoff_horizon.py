"""bench/roundoff_horizon.py: a contracting closed loop (the GC) keeps a 1e-12 m start shift
below 1e-6 for the whole flight; a shift large enough to be seen is not round-off."""

import importlib.util
from pathlib import Path

import pytest

_PATH = Path(__file__).resolve().parents[2] / "bench" / "roundoff_horizon.py"
_spec = importlib.util.spec_from_file_location("roundoff_horizon", _PATH)
horizon = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(horizon)


def test_the_gc_is_predictable_to_the_end_and_a_visible_shift_is_not():
    steps = horizon.predictable_steps("gc", "GC-Opt-Liss-FF", 2, 30, 1e-12)
    assert steps.tolist() == [30, 30]
    # a 1 mm shift moves the first step's position error by far more than 1e-6
    assert horizon.predictable_steps("gc", "GC-Opt-Liss-FF", 2, 30, 1e-3).tolist() == [0, 0]


def test_a_controller_without_a_kind_is_refused_by_name(capsys):
    with pytest.raises(SystemExit):
        horizon.main(["--controllers", "GC-Opt-Liss-FF"])
    assert "'GC-Opt-Liss-FF' is not KIND:NAME" in capsys.readouterr().err
