"""Optuna tuning of the GC: reproducible, resumable, several workers on one SQLite study."""

import json
from pathlib import Path

import optuna
import pytest

from quad_gc.gains import load_gains
from tests.training.tune_factories import ScoresTogether
from training import tune_gc, tuning
from training.tune_gc import TuneConfig, tune

SMALL = dict(episodes=3, steps=20, batch=2)


def _params(study):
    return [(t.params, t.value) for t in sorted(study.trials, key=lambda t: t.number)]


def test_fixed_seed_is_reproducible(tmp_path):
    runs = []
    for i in range(2):
        cfg = TuneConfig(trials=6, seed=3, storage=f"sqlite:///{tmp_path}/r{i}.db", **SMALL)
        runs.append(_params(tune(cfg, progress=False)))
    assert runs[0] == runs[1]
    assert len(runs[0]) == 6 and len({str(p) for p, _ in runs[0]}) == 6
    other = TuneConfig(trials=6, seed=4, storage=f"sqlite:///{tmp_path}/r2.db", **SMALL)
    assert _params(tune(other, progress=False)) != runs[0]


def test_study_resumes_to_the_requested_total(tmp_path):
    cfg = TuneConfig(trials=3, storage=f"sqlite:///{tmp_path}/s.db", **SMALL)
    tune(cfg, progress=False)
    study = tune(TuneConfig(**{**cfg.__dict__, "trials": 5}), progress=False)
    assert len(study.trials) == 5
    assert all(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials)
    # a killed run leaves RUNNING trials; --fail-stale marks them FAIL so the resume completes
    tune_gc.open_study(cfg).ask()
    assert tune_gc.fail_stale_trials(cfg) == 1
    study = tune(TuneConfig(**{**cfg.__dict__, "trials": 6}), progress=False)
    states = [t.state for t in study.trials]
    assert states.count(optuna.trial.TrialState.COMPLETE) == 6
    assert states.count(optuna.trial.TrialState.FAIL) == 1


def test_two_workers_share_one_sqlite_study(tmp_path):
    cfg = TuneConfig(trials=16, storage=f"sqlite:///{tmp_path}/w.db", episodes=2, steps=40, batch=2)
    (tmp_path / "arrived").mkdir()
    problem = ScoresTogether(tune_gc.GainProblem(cfg), tmp_path / "arrived", 2)
    study = tuning.tune(problem, workers=2, progress=False)
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert 16 <= len(done) <= 18  # workers may overshoot by one batch at the end
    assert {t.user_attrs["worker"] for t in done} == {0, 1}


def test_cli_writes_best_gains_yaml_with_metadata(tmp_path):
    out = tmp_path / "best.yaml"
    rc = tune_gc.main(
        [
            "--trials",
            "4",
            "--episodes",
            "3",
            "--steps",
            "20",
            "--batch",
            "2",
            "--mode",
            "pid",
            "--task",
            "hover",
            "--vehicle",
            "aerial_manipulator",
            "--dr",
            "0.2",
            "--storage",
            f"sqlite:///{tmp_path}/c.db",
            "--out",
            str(out),
            "--val-top-k",
            "3",
            "--val-episodes",
            "4",
            "--eval-episodes",
            "5",
            "--no-progress",
        ]
    )
    assert rc == 0
    g = load_gains(out, "aerial_manipulator")
    assert g.name == "GC-Opt-Hover-PID-DR20" and g.mode == "pid" and g.ki_xy >= 0
    md = g.metadata
    for key in (
        "task",
        "vehicle",
        "dynamics",
        "dr",
        "study",
        "trial",
        "objective",
        "command",
        "commit",
        "date",
        "episodes",
        "episode_seed",
        "trials_completed",
    ):
        assert key in md, key
    assert md["episode_purpose"] == "tune" and md["trials_completed"] == 4
    assert "--mode pid" in md["command"]
    study = optuna.load_study(study_name=md["study"], storage=md["storage"])
    assert study.best_value == pytest.approx(md["best_tune_objective"])
    # chosen on 'val' among the 3 best tuning trials, reported on 5 'eval' episodes
    top3 = sorted(study.trials, key=lambda t: t.value, reverse=True)[:3]
    assert set(md["val_rewards"]) == {t.number for t in top3}
    assert md["val_reward"] == max(md["val_rewards"].values())
    assert md["objective"] == pytest.approx(study.trials[md["trial"]].value)
    assert md["eval"]["episodes"] == 5 and md["eval"]["purpose"] == "eval"
    assert g.values() == pytest.approx(study.trials[md["trial"]].params)


def test_default_names():
    assert tune_gc.default_name(TuneConfig()) == "GC-Opt-Liss-FF"
    assert tune_gc.default_name(TuneConfig(dr=0.4)) == "GC-Opt-Liss-FF-DR40"
    assert tune_gc.default_name(TuneConfig(dynamics="realistic")) == "GC-Opt-Liss-FF-Realistic"
    assert tune_gc.default_name(TuneConfig(task="hover", mode="none")) == "GC-Opt-Hover-None"
    ref = TuneConfig(ff_derivatives="reference")
    assert tune_gc.default_name(ref) == "GC-Opt-Liss-FF-RefDerivs"
    wide = TuneConfig(range_scale=2.0)
    assert wide.study_name() != TuneConfig().study_name() and "range2" in wide.study_name()


def test_range_scale_widens_every_upper_bound():
    base = tune_gc.search_ranges("pid")
    wide = tune_gc.search_ranges("pid", 2.0)
    assert base["kR_xy"] == (0.0, 1000.0) and wide["kR_xy"] == (0.0, 2000.0)
    assert all(wide[k] == (lo, 2 * hi) for k, (lo, hi) in base.items())


def test_out_of_range_seed_and_worker_options_are_one_line(capsys):
    # issue 11: a huge --seed overflowed the episode hash with a traceback
    from training.tune_gc import parse_args

    for argv, needle in (
        (["--seed", str(10**20)], "--seed"),
        (["--seed", "-1"], "--seed"),
        (["--worker-index", "-1"], "--worker-index"),
        (["--heartbeat", "0"], "--heartbeat"),
    ):
        with pytest.raises(SystemExit) as exc:
            parse_args(argv)
        assert exc.value.code == 2 and needle in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["--vehicle", "nosuch"], "--vehicle: unknown vehicle 'nosuch'"),
        (["--storage", "bogus://x"], "--storage 'bogus://x' is not a usable database URL"),
        (["--device", "banana"], "'banana' is not a torch device"),
        (
            ["--out", "/proc/no/such/dir/g.yaml"],
            "--out '/proc/no/such/dir/g.yaml' cannot be written",
        ),
    ],
)
def test_bad_values_are_usage_errors_before_any_trial(argv, needle, capsys):
    """Issue 26: these were tracebacks, --out only after every trial had run."""
    with pytest.raises(SystemExit) as exc:
        tune_gc.parse_args(argv)
    err = capsys.readouterr().err
    assert exc.value.code == 2 and needle in err and "Traceback" not in err


def test_a_storage_schema_race_is_retried(monkeypatch, tmp_path):
    """Two workers starting on a fresh SQLite study race to create its schema; the loser's
    IntegrityError (alembic_version) is retried instead of killing the worker."""
    from sqlalchemy.exc import IntegrityError

    real, calls = optuna.storages.RDBStorage, []

    def racing(url, **kwargs):
        calls.append(url)
        if len(calls) == 1:
            raise IntegrityError("INSERT INTO alembic_version", {}, Exception("UNIQUE"))
        return real(url, **kwargs)

    monkeypatch.setattr(optuna.storages, "RDBStorage", racing)
    storage = tune_gc.make_storage(f"sqlite:///{tmp_path / 's.db'}")
    assert len(calls) == 2 and storage.get_all_studies() == []


def test_authors_pid_style_searches_the_attitude_integral_gains(tmp_path, capsys):
    """Issue 22.2: --pid-style authors names the set GC-Opt-*-PID-Authors, searches ki_R_xy in
    [0, 1000] and ki_R_z in [0, 20] besides the 10 PID gains, and needs --mode pid."""
    cfg = TuneConfig(
        mode="pid",
        pid_style="authors",
        task="hover",
        trials=2,
        storage=f"sqlite:///{tmp_path}/a.db",
        **SMALL,
    )
    assert tune_gc.default_name(cfg) == "GC-Opt-Hover-PID-Authors"
    assert tune_gc.default_name(TuneConfig(mode="pid")) == "GC-Opt-Liss-PID"
    assert "PID-Authors" in cfg.study_name()
    ranges = tune_gc.search_ranges("pid", pid_style="authors")
    assert ranges["ki_R_xy"] == (0.0, 1000.0) and ranges["ki_R_z"] == (0.0, 20.0)
    assert "ki_R_xy" not in tune_gc.search_ranges("pid") and len(ranges) == 12
    study = tune(cfg, progress=False)
    assert all(set(t.params) == set(ranges) for t in study.trials)
    g = tune_gc.best_gain_set(cfg, study, "cmd", eval_episodes=2, val_episodes=2, top_k=2)
    assert g.pid_style == "authors" and g.metadata["pid_style"] == "authors"
    assert g.ki_R_xy == study.trials[g.metadata["trial"]].params["ki_R_xy"]
    with pytest.raises(SystemExit) as exc:
        tune_gc.parse_args(["--pid-style", "authors"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "--pid-style 'authors' needs --mode 'pid'" in err


BASELINE = Path(__file__).resolve().parents[1] / "data" / "training" / "tune_gc_baseline.json"


@pytest.mark.parametrize("study", ["ff32", "pidauth64"])
def test_the_generic_tuning_loop_reproduces_the_one_file_tuner(study, tmp_path):
    """tune_gc is a client of training/tuning.py: the same command line gives the trials (every
    parameter exactly, values to float32 rounding), the chosen trial, its 'val' rewards, gains
    and held-out metrics that tune_gc.py gave before it was (commit 70dd6a2,
    tests/data/training/tune_gc_baseline.json): quadrotor FF float32, and the manipulator's
    authors' PID on hover at DR 0.2 in float64."""
    base = json.loads(BASELINE.read_text())["studies"][study]
    out = tmp_path / "g.yaml"
    argv = [*base["argv"], "--storage", f"sqlite:///{tmp_path}/s.db", "--out", str(out)]
    assert tune_gc.main(argv) == 0
    cfg, _ = tune_gc.parse_args(argv)
    trials = sorted(tune_gc.open_study(cfg).trials, key=lambda t: t.number)
    assert [(t.number, t.params) for t in trials] == [(n, p) for n, p, _ in base["trials"]]
    assert [t.value for t in trials] == pytest.approx([v for *_, v in base["trials"]], rel=1e-6)
    gains = load_gains(out, cfg.vehicle)
    md = gains.metadata
    assert gains.name == base["name"] and gains.values() == base["gains"]
    assert md["trial"] == base["trial"]
    assert {str(k): v for k, v in md["val_rewards"].items()} == pytest.approx(
        base["val_rewards"], abs=1e-5
    )
    for key, value in base["eval"].items():
        numeric = isinstance(value, float) or (
            isinstance(value, list) and value and isinstance(value[0], float)
        )
        assert md["eval"][key] == (pytest.approx(value, rel=1e-6) if numeric else value), key


def test_a_shipped_gain_files_held_out_metrics_are_what_the_generic_path_measures():
    """GC-Opt-Hover-PID (aerial manipulator, tuned 250 x 256 in float32): the generic held-out
    evaluation (trial_selection.held_out, 1000 'eval' episodes, seed 0) in float64 gives the file's
    recorded metrics to the float32 rounding of the original run."""
    gains = load_gains("GC-Opt-Hover-PID", "aerial_manipulator")
    md = gains.metadata
    cfg = TuneConfig(
        task=md["task"],
        vehicle="aerial_manipulator",
        dynamics=md["dynamics"],
        dr=md["dr"],
        mode=gains.mode,
        ff_derivatives=gains.ff_derivatives,
        pid_style=gains.pid_style,
        dtype="float64",
    )
    ev = tune_gc.held_out_metrics(cfg, gains, md["eval"]["episodes"], md["eval"]["seed"])
    assert ev["episodes"] == 1000 and ev["failures"] == md["eval"]["failures"] == 0
    for key in ("reward_mean", "reward_std", "reward_median", "pos_rmse_mean", "yaw_rmse_mean"):
        assert ev[key] == pytest.approx(md["eval"][key], abs=1e-5), key
