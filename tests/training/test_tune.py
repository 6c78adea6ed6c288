"""The generic tuner (python -m training.tune): any factory controller tuned by the GC's loop.
A GC written as a factory, tuned on the GC's search space, gets the trials tune_gc gets; the
parameter file records its provenance and held-out metrics and builds the controller again;
bad input is one line before any trial."""

import optuna
import pytest
import torch
import yaml

from quad_sim.controller_factory import build_factory_controller, load_params_file
from quad_sim.vehicles import QUADROTOR
from tests.training.tune_factories import ScoresTogether
from training import tune, tune_gc, tuning

SMALL = [
    "--episodes",
    "3",
    "--steps",
    "30",
    "--batch",
    "2",
    "--seed",
    "2",
    "--val-top-k",
    "2",
    "--val-episodes",
    "3",
    "--no-progress",
]
GC = "factory:tests.training.tune_factories:make_gc"


def _space(tmp_path, ranges: dict, name="space.yaml"):
    path = tmp_path / name
    path.write_text(
        yaml.safe_dump(
            {"parameters": {k: {"low": lo, "high": hi} for k, (lo, hi) in ranges.items()}},
            sort_keys=False,
        )
    )
    return path


def _trials(cfg):
    return sorted(tuning.open_study(cfg).trials, key=lambda t: t.number)


def test_a_gc_factory_tuned_on_the_gc_space_gets_tune_gcs_trials(tmp_path):
    space = _space(tmp_path, tune_gc.search_ranges("ff"))
    out = tmp_path / "gc.yaml"
    argv = [
        "--controller",
        GC,
        "--space",
        str(space),
        "--mode",
        "ff",
        "--trials",
        "4",
        *SMALL,
        "--eval-episodes",
        "4",
        "--storage",
        f"sqlite:///{tmp_path}/f.db",
        "--out",
        str(out),
    ]
    assert tune.main(argv) == 0
    gc_argv = [
        "--trials",
        "4",
        *SMALL,
        "--eval-episodes",
        "4",
        "--storage",
        f"sqlite:///{tmp_path}/g.db",
        "--out",
        str(tmp_path / "g.yaml"),
    ]
    assert tune_gc.main(gc_argv) == 0
    ours, theirs = _trials(tune.parse_args(argv)[0]), _trials(tune_gc.parse_args(gc_argv)[0])
    assert [t.params for t in ours] == [t.params for t in theirs]
    assert [t.value for t in ours] == pytest.approx([t.value for t in theirs], rel=1e-6)

    spec, params, md = load_params_file(out)
    gains = yaml.safe_load((tmp_path / "g.yaml").read_text())
    assert spec == "tests.training.tune_factories:make_gc" and params.pop("mode") == "ff"
    assert params == pytest.approx(gains["gains"]) and md["trial"] == gains["metadata"]["trial"]
    for key in (
        "study",
        "storage",
        "objective",
        "val_rewards",
        "trials_completed",
        "command",
        "commit",
        "date",
        "wall_time_s",
        "sampler",
    ):
        assert key in md, key
    assert md["controller"] == GC and md["trials_completed"] == 4 and md["episode_seed"] == 2
    assert md["command"].startswith("python -m training.tune --controller " + GC)
    assert md["eval"]["episodes"] == 4 and md["eval"]["purpose"] == "eval"
    assert md["eval"]["reward_mean"] == pytest.approx(
        gains["metadata"]["eval"]["reward_mean"], rel=1e-6
    )
    controller = build_factory_controller(
        spec, QUADROTOR, torch.float32, params={**params, "mode": "ff"}
    )
    assert controller.gain_set.kp_xy == params["kp_xy"]


def test_a_study_resumes_and_two_workers_share_it(tmp_path, monkeypatch):
    space = _space(tmp_path, {"kp_xy": (1.0, 30.0), "kR_xy": (50.0, 900.0)})
    base = [
        "--controller",
        GC,
        "--space",
        str(space),
        *SMALL,
        "--eval-episodes",
        "0",
        "--storage",
        f"sqlite:///{tmp_path}/r.db",
        "--out",
        str(tmp_path / "p.yaml"),
    ]
    assert tune.main([*base, "--trials", "3"]) == 0
    (tmp_path / "arrived").mkdir()
    together = tuning.tune
    monkeypatch.setattr(
        tuning,
        "tune",
        lambda problem, **kw: together(ScoresTogether(problem, tmp_path / "arrived", 2), **kw),
    )
    assert tune.main([*base, "--trials", "8", "--workers", "2"]) == 0
    trials = _trials(tune.parse_args([*base, "--trials", "8"])[0])
    done = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert 8 <= len(done) <= 10 and {t.user_attrs["worker"] for t in done[3:]} == {0, 1}
    assert all(set(t.params) == {"kp_xy", "kR_xy"} for t in done)
    _, _, md = load_params_file(tmp_path / "p.yaml")
    assert len(md["command_history"]) == 2 and "eval" not in md


def test_resuming_a_study_with_another_search_space_is_refused_before_any_trial(tmp_path, capsys):
    base = [
        "--controller",
        GC,
        *SMALL,
        "--eval-episodes",
        "0",
        "--trials",
        "2",
        "--storage",
        f"sqlite:///{tmp_path}/r.db",
        "--out",
        str(tmp_path / "p.yaml"),
    ]
    narrow = _space(tmp_path, {"kp_xy": (1.0, 30.0), "kR_xy": (50.0, 900.0)})
    assert tune.main([*base, "--space", str(narrow)]) == 0
    wide = _space(tmp_path, {"kp_xy": (1.0, 60.0), "kR_xy": (50.0, 900.0)}, "wide.yaml")
    more = [*base[:-6], "--trials", "4", *base[-4:], "--space", str(wide)]
    with pytest.raises(SystemExit) as exit_info:
        tune.main(more)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "holds trials of another search space" in err
    assert "kp_xy: [1.0, 30.0] in the study, [1.0, 60.0] here" in err and "kR_xy" not in err
    cfg = tune.parse_args([*base, "--space", str(narrow)])[0]
    assert len(_trials(cfg)) == 2
    assert len(tuning.open_study(cfg).user_attrs["commands"]) == 1  # the refused one not kept


@pytest.mark.parametrize(
    "controller,ranges,needle",
    [
        (GC, {"kq_xy": (0.0, 1.0)}, "does not accept parameter 'kq_xy'"),
        (GC, {"kp_xy": (3.0, 1.0)}, "low 3.0 > high 1.0"),
        (
            "factory:tests.training.tune_factories:not_a_controller",
            {"gain": (0.0, 1.0)},
            "returned a dict, not a Controller",
        ),
        (
            "factory:no_such_module_xyz:make",
            {"k": (0.0, 1.0)},
            "no module named 'no_such_module_xyz'",
        ),
        (
            "factory:tests.training.tune_factories:nope",
            {"k": (0.0, 1.0)},
            "module 'tests.training.tune_factories' has no 'nope'",
        ),
    ],
)
def test_bad_input_is_one_line_before_any_trial(controller, ranges, needle, tmp_path, capsys):
    space = _space(tmp_path, ranges)
    db = tmp_path / "never.db"
    with pytest.raises(SystemExit) as exc:
        tune.parse_args(
            ["--controller", controller, "--space", str(space), "--storage", f"sqlite:///{db}"]
        )
    err = capsys.readouterr().err
    assert exc.value.code == 2 and needle in err and "Traceback" not in err
    assert len(err.strip().splitlines()[-1]) > 0 and not db.exists()


def test_missing_controller_space_or_mode_the_factory_lacks_are_usage_errors(tmp_path, capsys):
    space = _space(tmp_path, {"gain": (0.0, 1.0)})
    for argv, needle in (
        (["--space", str(space)], "--controller is required"),
        (["--controller", GC], "--space is required"),
        (
            ["--controller", GC, "--space", str(tmp_path / "none.yaml")],
            "--space: search space file",
        ),
        (
            [
                "--controller",
                "factory:tests.training.tune_factories:not_a_controller",
                "--space",
                str(space),
                "--mode",
                "ff",
            ],
            "does not accept parameter 'mode'",
        ),
    ):
        with pytest.raises(SystemExit) as exc:
            tune.parse_args(argv)
        assert exc.value.code == 2 and needle in capsys.readouterr().err, argv
