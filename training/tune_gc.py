"""Tune the geometric controller's gains with Optuna TPE on the task objective (SPEC.md).

    python -m training.tune_gc --task lissajous --vehicle quadrotor --mode ff \
        --trials 250 --episodes 256 --seed 0 --out runs/tuning/GC-Opt-Liss-FF.yaml

Every trial is scored by the mean average reward (the RL training reward, delta_p = 0.1) over a
fixed, seeded set of *tuning* episodes (purpose 'tune': never an evaluation episode) of the chosen
task, vehicle, dynamics, DR level and reference mode. The study lives in an Optuna RDB storage
(SQLite by default: sqlite:///runs/tuning/<study>.db), so it resumes, and several processes
(`--workers`) or machines (a shared database URL) add trials to one study; `--trials` is the total
number of trials the study should reach.

Speed: trials are asked in batches of `--batch` and evaluated in ONE batched rollout (each
vehicle carries the gains of its trial), which amortises the per-step overhead of the simulator.
With one worker and a fixed --seed the study is reproducible (TPESampler(seed), asks in order).
The best gains are written as YAML with the study, trial, objective value, command line, commit.
"""

import argparse
import dataclasses
import datetime as _dt
import math
import multiprocessing as mp
import os
import shlex
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import optuna
import torch

from quad_eval.metrics import EpisodeMetrics, summarize
from quad_eval.objective import ObjectiveConfig
from quad_eval.rollout import RolloutConfig, rollout
from quad_eval.run_metadata import commit_label
from quad_gc.controller import GeometricController, gain_tensors
from quad_gc.gains import (
    ATTITUDE_INTEGRAL_SEARCH_RANGES,
    INTEGRAL_SEARCH_RANGES,
    MODES,
    SEARCH_RANGES,
    GainSet,
    save_gains,
    tuned_gain_names,
)
from quad_gc.geometric import FF_DERIVATIVES, PID_STYLES
from quad_sim.devices import device_arg
from quad_sim.dynamics import DynamicsConfig
from quad_sim.episodes import make_episodes
from quad_sim.tasks import EPISODE_STEPS
from quad_sim.vehicles import load_vehicle

TASK_LABELS = {"lissajous": "Liss", "hover": "Hover"}
HEARTBEAT_S = 5
"""Seconds between the heartbeats a worker records for the trials it is evaluating."""
MODE_LABELS = {"ff": "FF", "none": "None", "pid": "PID"}
PID_STYLE_LABELS = {"project": "", "authors": "-Authors"}


@dataclass(frozen=True)
class TuneConfig:
    task: str = "lissajous"
    vehicle: str = "quadrotor"
    dynamics: str = "simple"
    dr: float = 0.0
    """Domain randomisation level of the tuning episodes."""
    mode: str = "ff"
    ff_derivatives: str = "full"
    """What the GC's w_d, dw_d differentiate: 'full' (with feedback terms) or 'reference'."""
    pid_style: str = "project"
    """Integrals of mode 'pid': 'project' (position, anti-windup) or 'authors' (position and
    attitude, no anti-windup; also searches ki_R_xy, ki_R_z)."""
    range_scale: float = 1.0
    """Factor on every upper bound of the search ranges (1 = the published ranges)."""
    trials: int = 250
    """Total trials the study should reach (a resumed study runs only the remainder)."""
    episodes: int = 256
    seed: int = 0
    """Seed of the tuning episodes and of the TPE sampler."""
    batch: int = 10
    """Trials asked and evaluated together in one batched rollout."""
    steps: int = EPISODE_STEPS
    storage: str | None = None
    study: str | None = None
    device: str = "cpu"
    dtype: str = "float32"
    threads: int = 1
    worker_index: int = 0
    """Offset of this process's workers among all processes sharing the study (several
    machines: 0, 1, 2, ...); seeds their samplers apart. Not part of the study's identity."""
    heartbeat: int = HEARTBEAT_S
    """Seconds between trial heartbeats (a dead worker's trials are retried after 6 x this)."""

    def study_name(self) -> str:
        if self.study:
            return self.study
        name = default_name(self) + f"-{self.vehicle}-s{self.seed}-n{self.episodes}"
        return name + (f"-range{self.range_scale:g}" if self.range_scale != 1.0 else "")

    def storage_url(self) -> str:
        if self.storage:
            return self.storage
        Path("runs/tuning").mkdir(parents=True, exist_ok=True)
        return f"sqlite:///runs/tuning/{self.study_name()}.db"


def default_name(cfg: TuneConfig) -> str:
    """Gain-set name: GC-Opt-<Liss|Hover>-<FF|None|PID[-Authors]>[-DR20][-Realistic]."""
    name = f"GC-Opt-{TASK_LABELS[cfg.task]}-{MODE_LABELS[cfg.mode]}"
    if cfg.mode == "pid":
        name += PID_STYLE_LABELS[cfg.pid_style]
    if cfg.dr > 0:
        name += f"-DR{round(cfg.dr * 100)}"
    if cfg.dynamics == "realistic":
        name += "-Realistic"
    if cfg.ff_derivatives != "full":
        name += "-RefDerivs"
    return name


def gain_names(mode: str, pid_style: str = "project") -> tuple[str, ...]:
    """The gains searched for a mode and pid_style (quad_gc.gains.tuned_gain_names)."""
    return tuned_gain_names(mode, pid_style)


def search_ranges(mode: str, range_scale: float = 1.0,
                  pid_style: str = "project") -> dict[str, tuple[float, float]]:
    """{gain: (low, high)} searched for a mode (and pid_style); every upper bound times
    range_scale."""
    ranges = {**SEARCH_RANGES, **INTEGRAL_SEARCH_RANGES, **ATTITUDE_INTEGRAL_SEARCH_RANGES}
    return {k: (ranges[k][0], ranges[k][1] * range_scale)
            for k in tuned_gain_names(mode, pid_style)}


def suggest(trial: optuna.Trial, mode: str, range_scale: float = 1.0,
            pid_style: str = "project") -> dict:
    return {k: trial.suggest_float(k, lo, hi)
            for k, (lo, hi) in search_ranges(mode, range_scale, pid_style).items()}


class Evaluator:
    """Scores batches of gain sets on the fixed tuning episodes (one batched rollout each)."""

    def __init__(self, cfg: TuneConfig, purpose: str = "tune", episodes: int | None = None,
                 seed: int | None = None):
        self.cfg = cfg
        self.dtype = getattr(torch, cfg.dtype)
        self.vehicle = load_vehicle(cfg.vehicle)
        self.num_episodes = cfg.episodes if episodes is None else episodes
        self.episodes = make_episodes(cfg.task, cfg.seed if seed is None else seed,
                                      range(self.num_episodes), purpose=purpose,
                                      device=cfg.device, dtype=self.dtype)
        self.rollout_cfg = RolloutConfig(
            vehicle=self.vehicle,
            dynamics=DynamicsConfig(model=cfg.dynamics),
            dr_level=cfg.dr, objective=ObjectiveConfig(), steps=cfg.steps)

    def gain_set(self, values: dict, **kw) -> GainSet:
        return GainSet(**values, mode=self.cfg.mode, ff_derivatives=self.cfg.ff_derivatives,
                       pid_style=self.cfg.pid_style, vehicle=self.vehicle.name, **kw)

    def metrics(self, sets: list[GainSet]) -> EpisodeMetrics:
        """Per-episode metrics of every set, one batched rollout: set i, episode j at row
        i * episodes + j."""
        k, e = len(sets), self.num_episodes
        eps = self.episodes.index(torch.arange(e, device=self.episodes.indices.device).repeat(k))
        gains = gain_tensors(sets, repeat=e, device=self.cfg.device, dtype=self.dtype)
        ctrl = GeometricController(gains, self.vehicle, mode=self.cfg.mode, device=self.cfg.device,
                                   dtype=self.dtype,
                                   ff_derivatives=self.cfg.ff_derivatives,
                                   pid_style=self.cfg.pid_style)
        with torch.inference_mode():
            return rollout(ctrl, eps, self.rollout_cfg).metrics

    def score(self, sets: list[GainSet]) -> list[float]:
        """Mean average reward of each set over this evaluator's episodes."""
        reward = self.metrics(sets).reward.view(len(sets), self.num_episodes)
        values = reward.double().mean(1).cpu().tolist()
        return [v if math.isfinite(v) else -1e3 for v in values]


def _sampler(seed: int) -> optuna.samplers.TPESampler:
    return optuna.samplers.TPESampler(seed=seed, constant_liar=True)


GRACE_PERIODS = 6
"""A RUNNING trial whose heartbeat is older than GRACE_PERIODS x heartbeat belongs to a dead
worker (killed process or machine): another worker marks it FAIL and runs a retry of it with the
same gains (optuna's RetryFailedTrialCallback), so a killed worker loses no trial."""


STORAGE_ATTEMPTS = 5
"""Tries to open an RDB storage: workers starting together on a fresh database race to create
its schema (one gets IntegrityError on alembic_version, or 'database is locked'); the loser
retries once the winner's schema is in."""


def make_storage(url: str, heartbeat: int = HEARTBEAT_S) -> optuna.storages.RDBStorage:
    """An RDB storage (SQLite file, PostgreSQL, MySQL URL) with heartbeats on."""
    from optuna.storages import RDBStorage, RetryFailedTrialCallback
    from sqlalchemy.exc import IntegrityError, OperationalError

    for attempt in range(STORAGE_ATTEMPTS):
        try:
            return RDBStorage(
                url, heartbeat_interval=heartbeat, grace_period=GRACE_PERIODS * heartbeat,
                heartbeat_stale_trial_callback=RetryFailedTrialCallback(max_retry=3))
        except (IntegrityError, OperationalError):
            if attempt == STORAGE_ATTEMPTS - 1:
                raise
            time.sleep(0.2 * (attempt + 1))
    raise AssertionError("unreachable")


def check_storage_url(url: str) -> None:
    """ValueError in one line when URL is not an RDB URL whose database driver is installed."""
    from sqlalchemy.engine import make_url
    from sqlalchemy.exc import ArgumentError, NoSuchModuleError

    try:
        make_url(url).get_dialect()
    except (ArgumentError, NoSuchModuleError, ValueError) as exc:
        raise ValueError(f"--storage '{url}' is not a usable database URL (e.g. "
                         f"sqlite:///study.db, postgresql+psycopg2://user@host/db): "
                         f"{str(exc).splitlines()[0]}") from None
    except ImportError as exc:
        raise ValueError(f"--storage '{url}': its database driver is not installed "
                         f"({exc.name or exc})") from None


def check_writable(path: Path, what: str) -> None:
    """ValueError naming WHAT when PATH cannot be written (checked before hours of work)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        probe = path.parent / f".{path.name}.probe"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise ValueError(f"{what} '{path}' cannot be written: {exc.strerror or exc}") from None


def open_study(cfg: TuneConfig, seed_offset: int = 0) -> optuna.Study:
    return optuna.create_study(study_name=cfg.study_name(),
                               storage=make_storage(cfg.storage_url(), cfg.heartbeat),
                               direction="maximize", load_if_exists=True,
                               sampler=_sampler(cfg.seed + seed_offset))


class _Heartbeat:
    """Records a heartbeat for the trials this worker is evaluating, every `interval` s, from a
    thread (optuna does this itself only inside study.optimize; we ask and tell in batches)."""

    def __init__(self, storage, interval: float):
        import threading

        self.storage, self.interval = storage, interval
        self.ids: set[int] = set()
        self.lock = threading.Lock()
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _beat(self):
        with self.lock:
            ids = list(self.ids)
        for trial_id in ids:
            try:
                self.storage.record_heartbeat(trial_id)
            except Exception:  # a finished trial, a transient database error: next beat
                pass

    def _run(self):
        while not self.stop.wait(self.interval):
            self._beat()

    def track(self, trial_ids):
        with self.lock:
            self.ids |= set(trial_ids)
        self._beat()

    def untrack(self, trial_ids):
        with self.lock:
            self.ids -= set(trial_ids)

    def close(self):
        self.stop.set()


def _counted(study: optuna.Study) -> int:
    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.RUNNING,
              optuna.trial.TrialState.WAITING)
    return len(study.get_trials(deepcopy=False, states=states))


def fail_stale_trials(cfg: TuneConfig) -> int:
    """Mark the study's RUNNING/WAITING trials FAIL (left by a killed run). Only safe while no
    other worker is running on the study. Returns how many were marked."""
    study = open_study(cfg)
    stale = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,
                                                     optuna.trial.TrialState.WAITING))
    for t in stale:
        study.tell(t.number, state=optuna.trial.TrialState.FAIL)
    return len(stale)


def run_worker(cfg: TuneConfig, worker: int = 0, progress: bool = True) -> int:
    """Add trials to the study until it holds cfg.trials; returns the trials this worker ran.
    Worker w > 0 seeds its sampler with seed + w (workers must not propose identical points)."""
    torch.set_num_threads(cfg.threads)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = open_study(cfg, seed_offset=worker)
    evaluator = Evaluator(cfg)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=cfg.trials, initial=min(_counted(study), cfg.trials), unit="trial",
                   desc=f"tune {cfg.study_name()}" + (f" [w{worker}]" if worker else ""))
    heartbeat = _Heartbeat(study._storage, cfg.heartbeat)
    ran, waited = 0, None
    quiet = warnings.catch_warnings()
    quiet.__enter__()
    # we record heartbeats ourselves (_Heartbeat) around ask/tell, and fail_stale_trials is
    # "experimental" since optuna 2.9: neither warning is news to the user
    warnings.filterwarnings("ignore", message="Heartbeat of storage is supposed")
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    try:
        while True:
            optuna.storages.fail_stale_trials(study)  # a dead worker's trials: FAIL + retry
            waiting = len(study.get_trials(deepcopy=False,
                                           states=(optuna.trial.TrialState.WAITING,)))
            todo = min(cfg.batch, cfg.trials - _counted(study) + waiting)
            if todo <= 0:
                running = study.get_trials(deepcopy=False,
                                           states=(optuna.trial.TrialState.RUNNING,))
                if not running:
                    break
                # another worker's trials: they complete, or go stale and are retried here
                waited = waited or time.monotonic()
                if time.monotonic() - waited > 4 * GRACE_PERIODS * cfg.heartbeat:
                    # a worker killed between ask and its first heartbeat leaves a RUNNING
                    # trial that never goes stale: do not wait for it forever
                    print(f"tune_gc: warning: trial(s) {[t.number for t in running]} still "
                          "RUNNING without a live worker's heartbeat; `--fail-stale` (with no "
                          "other worker running) marks them FAIL", file=sys.stderr)
                    break
                time.sleep(cfg.heartbeat)
                continue
            waited = None
            trials = [study.ask() for _ in range(todo)]
            heartbeat.track(t._trial_id for t in trials)
            sets = [evaluator.gain_set(suggest(t, cfg.mode, cfg.range_scale, cfg.pid_style))
                    for t in trials]
            for trial in trials:
                trial.set_user_attr("worker", worker)
            for trial, value in zip(trials, evaluator.score(sets), strict=True):
                study.tell(trial, value)
            heartbeat.untrack(t._trial_id for t in trials)
            ran += todo
            if bar is not None:
                bar.update(todo)
                bar.set_postfix(best=f"{study.best_value:.3f}")
    finally:
        heartbeat.close()
        quiet.__exit__(None, None, None)
    if bar is not None:
        bar.close()
    return ran


def _worker_main(cfg: TuneConfig, worker: int, progress: bool):
    run_worker(cfg, worker, progress)


VAL_TOP_K = 5
"""The best trials on the tuning episodes that are re-scored on 'val' episodes to choose one."""
VAL_EPISODES = 256
EVAL_EPISODES = 1000
"""Held-out 'eval' episodes (seed 0) whose metrics go into the gain file (reported only)."""


def choose_on_val(cfg: TuneConfig, study: optuna.Study, top_k: int = VAL_TOP_K,
                  episodes: int = VAL_EPISODES) -> tuple[optuna.trial.FrozenTrial, dict]:
    """Re-score the study's top_k trials (by tuning objective) on `episodes` validation
    episodes (purpose 'val', seed cfg.seed) and return the best one with {trial: val reward}.
    Choosing on 'val' guards against a trial that is lucky on the 256 tuning episodes."""
    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    top = sorted(complete, key=lambda t: t.value, reverse=True)[:top_k]
    evaluator = Evaluator(cfg, purpose="val", episodes=episodes)
    names = tuned_gain_names(cfg.mode, cfg.pid_style)
    sets = [evaluator.gain_set({k: float(t.params[k]) for k in names}) for t in top]
    scores = evaluator.score(sets)
    best = max(range(len(top)), key=lambda i: scores[i])
    return top[best], {t.number: round(v, 6) for t, v in zip(top, scores, strict=True)}


def held_out_metrics(cfg: TuneConfig, gains: GainSet, episodes: int = EVAL_EPISODES,
                     seed: int = 0) -> dict:
    """Summary on `episodes` 'eval' episodes (seed) under the tuning conditions (task, vehicle,
    dynamics, DR): reported in the gain file, never used to choose."""
    evaluator = Evaluator(cfg, purpose="eval", episodes=episodes, seed=seed)
    out = summarize(evaluator.metrics([gains]))
    out.update({"purpose": "eval", "seed": seed, "task": cfg.task, "dynamics": cfg.dynamics,
                "dr": cfg.dr, "delta_p": ObjectiveConfig().delta_p})
    return out


def best_gain_set(cfg: TuneConfig, study: optuna.Study, command: str, name: str | None = None,
                  elapsed_s: float | None = None, eval_episodes: int = EVAL_EPISODES,
                  val_episodes: int = VAL_EPISODES, top_k: int = VAL_TOP_K) -> GainSet:
    """The shipped set: the best of the top_k trials on 'val', with its provenance and its
    metrics on eval_episodes 'eval' episodes (seed 0; 0: none)."""
    best, val_scores = choose_on_val(cfg, study, top_k, val_episodes)
    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    metadata = {
        "task": cfg.task, "vehicle": cfg.vehicle, "dynamics": cfg.dynamics, "dr": cfg.dr,
        "mode": cfg.mode, "ff_derivatives": cfg.ff_derivatives,
        **({"pid_style": cfg.pid_style} if cfg.mode == "pid" else {}),
        "optimisation": "Opt (Optuna TPE)",
        "search_ranges": {k: list(v) for k, v in search_ranges(cfg.mode, cfg.range_scale,
                                                               cfg.pid_style).items()},
        "study": cfg.study_name(), "storage": cfg.storage_url(), "trial": best.number,
        "objective": float(best.value),
        "objective_name": "mean average reward (r/dt, delta_p = 0.1, squared kernel)",
        "best_tune_trial": study.best_trial.number, "best_tune_objective": study.best_value,
        "selection": f"best 'val' reward ({val_episodes} episodes, seed {cfg.seed}) of the "
                     f"{top_k} best trials on the tuning episodes",
        "val_rewards": val_scores, "val_reward": val_scores[best.number],
        "trials_completed": len(complete), "episodes": cfg.episodes, "episode_seed": cfg.seed,
        "episode_purpose": "tune", "steps": cfg.steps, "batch": cfg.batch,
        "sampler": f"TPESampler(seed={cfg.seed}, constant_liar=True)",
        "dtype": cfg.dtype, "device": cfg.device,
        "command": command, "commit": commit_label(),
        "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }
    if elapsed_s is not None:
        metadata["wall_time_s"] = round(elapsed_s, 1)
    tuning_s = study.user_attrs.get("tuning_wall_time_s")
    if tuning_s is not None:
        metadata["tuning_wall_time_s"] = round(tuning_s, 1)   # all invocations' trials
    history = study.user_attrs.get("commands")
    if history and history != [command]:
        metadata["command_history"] = list(history)   # a resumed study: every invocation
    values = {k: float(best.params[k]) for k in tuned_gain_names(cfg.mode, cfg.pid_style)}
    gains = GainSet(**values, mode=cfg.mode, ff_derivatives=cfg.ff_derivatives,
                    pid_style=cfg.pid_style, vehicle=cfg.vehicle, name=name or default_name(cfg),
                    metadata=metadata)
    if eval_episodes > 0:
        metadata["eval"] = held_out_metrics(cfg, gains, eval_episodes)
    return gains


def tune(cfg: TuneConfig, workers: int = 1, progress: bool = True) -> optuna.Study:
    """Run (or resume) the study with `workers` processes; returns the study."""
    if cfg.mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got '{cfg.mode}'")
    if cfg.pid_style != "project" and cfg.mode != "pid":
        raise ValueError(f"pid_style '{cfg.pid_style}' needs mode 'pid', got '{cfg.mode}'")
    open_study(cfg)                                   # create once before the workers race
    first = cfg.worker_index * workers
    if workers <= 1:
        run_worker(cfg, first, progress)
    else:
        ctx = mp.get_context("spawn")
        procs = [ctx.Process(target=_worker_main, args=(cfg, first + w, progress and w == 0))
                 for w in range(workers)]
        for p in procs:
            p.start()
        for p in procs:
            p.join()
        bad = [p.exitcode for p in procs if p.exitcode != 0]
        if bad:
            raise RuntimeError(f"tuning worker(s) failed with exit code(s) {bad}")
    return open_study(cfg)


def parse_args(argv=None) -> tuple[TuneConfig, argparse.Namespace]:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", choices=("lissajous", "hover"), default="lissajous")
    p.add_argument("--vehicle", default="quadrotor", help="quadrotor | aerial_manipulator | YAML")
    p.add_argument("--dynamics", choices=("simple", "realistic"), default="simple")
    p.add_argument("--dr", type=float, default=0.0,
                   help="DR level of the tuning episodes (0, 0.2, 0.4)")
    p.add_argument("--mode", choices=MODES, default="ff", help="reference information")
    p.add_argument("--ff-derivatives", choices=FF_DERIVATIVES, default="full",
                   help="what w_d, dw_d differentiate: the desired force with its feedback "
                        "terms (full) or the reference alone (reference)")
    p.add_argument("--pid-style", choices=PID_STYLES, default="project",
                   help="integrals of --mode pid: project (position integral with anti-windup) "
                        "or authors (position and attitude integrals, no anti-windup; searches "
                        "ki_R_xy, ki_R_z too)")
    p.add_argument("--range-scale", type=float, default=1.0,
                   help="factor on every upper bound of the search ranges (1 = published)")
    p.add_argument("--trials", type=int, default=250, help="total trials of the study")
    p.add_argument("--episodes", type=int, default=256, help="tuning episodes per trial")
    p.add_argument("--seed", type=int, default=0, help="episode and sampler seed")
    p.add_argument("--workers", type=int, default=1, help="processes sharing the study")
    p.add_argument("--batch", type=int, default=10, help="trials evaluated per batched rollout")
    p.add_argument("--steps", type=int, default=EPISODE_STEPS, help="control steps per episode")
    p.add_argument("--storage", default=None,
                   help="Optuna RDB URL (default sqlite:///runs/tuning/<study>.db)")
    p.add_argument("--study", default=None, help="study name (default from the options)")
    p.add_argument("--name", default=None, help="gain-set name (default GC-Opt-<task>-<mode>...)")
    p.add_argument("--out", default=None, help="best-gains YAML (default runs/tuning/<name>.yaml)")
    p.add_argument("--device", default="cpu", type=device_arg, help="cpu | cuda | cuda:N")
    p.add_argument("--dtype", choices=("float32", "float64"), default="float32")
    p.add_argument("--threads", type=int, default=1, help="torch threads per worker")
    p.add_argument("--worker-index", type=int, default=0,
                   help="machines sharing one study (--storage URL): 0, 1, 2, ... so that their "
                        "samplers propose different points (the episodes stay the same)")
    p.add_argument("--heartbeat", type=int, default=HEARTBEAT_S,
                   help="seconds between trial heartbeats; a dead worker's RUNNING trials are "
                        "retried by the others after 6 x this")
    p.add_argument("--val-top-k", type=int, default=VAL_TOP_K,
                   help="best trials (on the tuning episodes) re-scored on 'val' to choose one")
    p.add_argument("--val-episodes", type=int, default=VAL_EPISODES,
                   help="validation episodes that choose among them")
    p.add_argument("--eval-episodes", type=int, default=EVAL_EPISODES,
                   help="held-out 'eval' episodes (seed 0) reported in the file (0: none)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--fail-stale", action="store_true",
                   help="before starting, mark RUNNING trials left by a killed run as FAIL "
                        "(only when no other worker is using the study)")
    args = p.parse_args(argv)
    if not 0 <= args.seed <= 2**63 - 1:
        p.error(f"--seed must be in 0..2^63-1, got {args.seed}")
    if args.worker_index < 0 or args.heartbeat < 1:
        p.error("--worker-index must be >= 0 and --heartbeat >= 1")
    if args.trials < 1 or args.episodes < 1 or args.batch < 1 or args.workers < 1:
        p.error("--trials, --episodes, --batch and --workers must be >= 1")
    if args.val_top_k < 1 or args.val_episodes < 1 or args.eval_episodes < 0:
        p.error("--val-top-k and --val-episodes must be >= 1, --eval-episodes >= 0")
    if args.pid_style != "project" and args.mode != "pid":
        p.error(f"--pid-style {args.pid_style} needs --mode pid, got --mode {args.mode}")
    if not (math.isfinite(args.range_scale) and args.range_scale > 0):
        p.error(f"--range-scale must be a positive number, got {args.range_scale}")
    try:
        load_vehicle(args.vehicle)
        if args.storage:
            check_storage_url(args.storage)
        if args.out:
            check_writable(Path(args.out), "--out")
    except ValueError as exc:
        p.error(str(exc) if str(exc).startswith("--") else f"--vehicle: {exc}")
    fields = {f.name for f in dataclasses.fields(TuneConfig)}
    cfg = TuneConfig(**{k: v for k, v in vars(args).items() if k in fields})
    return cfg, args


def main(argv=None) -> int:
    cfg, args = parse_args(argv)
    command = "python -m training.tune_gc " + shlex.join(sys.argv[1:] if argv is None else argv)
    start = time.monotonic()
    if args.fail_stale:
        print(f"marked {fail_stale_trials(cfg)} stale trial(s) FAIL")
    log = open_study(cfg)
    log.set_user_attr("commands", list(log.user_attrs.get("commands", [])) + [command])
    study = tune(cfg, workers=args.workers, progress=not args.no_progress)
    study.set_user_attr("tuning_wall_time_s", float(study.user_attrs.get("tuning_wall_time_s", 0.0))
                        + time.monotonic() - start)
    gains = best_gain_set(cfg, study, command, args.name, time.monotonic() - start,
                          args.eval_episodes, args.val_episodes, args.val_top_k)
    out = Path(args.out or f"runs/tuning/{gains.name}.yaml")
    save_gains(gains, out, header=f"{gains.name}: produced by\n  {command}")
    md = gains.metadata
    held_out = (f"; held-out eval reward {md['eval']['reward_mean']:.4f} "
                f"({md['eval']['failures']} failures)" if "eval" in md else "")
    print(f"chosen trial {md['trial']} (tune {md['objective']:.4f}, val "
          f"{md['val_reward']:.4f}){held_out} -> {out}")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.exit(main())
