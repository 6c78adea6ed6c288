"""The one tuning loop: any controller's declared parameters optimised with Optuna TPE on the
task objective, exactly as GC-Opt is tuned (SPEC.md).

Every trial is scored by the mean average reward (the RL training reward, delta_p = 0.1) over a
fixed, seeded set of 'tune' episodes (never an evaluation episode) under the study's task,
vehicle, dynamics and DR level. Trials are asked in batches and told back in order, so with one
worker and a fixed seed a study is reproducible (TPESampler(seed)). The study lives in an
Optuna RDB storage (training/optuna_storage.py): it resumes, and several workers or machines add
trials to it until it holds `trials`. The shipped choice is the best of the `val_top_k` best
trials re-scored on 'val' episodes (a trial lucky on the tuning episodes is not chosen), and its
metrics on held-out 'eval' episodes (seed 0) are reported, never used to choose (that choice
and its provenance: training/trial_selection.py).

A *problem* says what is tuned: `cfg` (a TuningConfig), `space` (training/search_space.py) and
`rewards(param_sets, condition) -> (sets, episodes) tensor` / `metrics(params, condition)`;
training/tune_gc.py (the GC, every trial of a batch in one rollout) and training/tune.py (any
factory:MODULE:FUNCTION controller) provide one. A problem must pickle (spawned workers).
"""

import math
import multiprocessing as mp
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import optuna
import torch

from quad_eval.evaluation import Condition
from quad_sim.devices import device_arg
from quad_sim.dynamics import MODELS
from quad_sim.tasks import EPISODE_STEPS, TASKS
from training import optuna_storage as storage
from training.optuna_storage import HEARTBEAT_S

FAILED_SCORE = -1e3
"""The objective of a trial whose mean reward is not finite."""
TASK_LABELS = {"lissajous": "Liss", "hover": "Hover"}
MODE_LABELS = {"ff": "FF", "none": "None", "pid": "PID"}
"""Reference-information modes (SPEC.md) as set names write them."""


@dataclass(frozen=True)
class TuningConfig:
    """What every tuning study has: its episodes, trial budget, storage and compute."""

    task: str = field(default="lissajous", metadata={"choices": tuple(TASKS)})
    """Task of the tuning, validation and held-out episodes."""
    vehicle: str = "quadrotor"
    """quadrotor | aerial_manipulator | a vehicle YAML file."""
    dynamics: str = field(default="simple", metadata={"choices": MODELS})
    """Plant model: simple or realistic."""
    dr: float = 0.0
    """Domain randomisation level of the episodes (0, 0.2, 0.4)."""
    trials: int = 250
    """Total trials the study should reach (a resumed study runs only the remainder)."""
    episodes: int = 256
    """Tuning episodes per trial."""
    seed: int = 0
    """Seed of the tuning episodes and of the TPE sampler."""
    batch: int = 10
    """Trials asked and evaluated together (the GC: in one batched rollout)."""
    steps: int = EPISODE_STEPS
    """Control steps per episode."""
    storage: str | None = None
    """Optuna RDB URL (none: sqlite:///runs/tuning/<study>.db)."""
    study: str | None = None
    """Study name (none: from the options)."""
    device: str = field(default="cpu", metadata={"type": device_arg})
    """cpu | cuda | cuda:N."""
    dtype: str = field(default="float32", metadata={"choices": ("float32", "float64")})
    """Precision of the rollouts: float32 or float64."""
    threads: int = 1
    """torch threads per worker."""
    worker_index: int = 0
    """Offset of this process's workers among all processes sharing the study (several
    machines: 0, 1, 2, ...); seeds their samplers apart. Not part of the study's identity."""
    heartbeat: int = HEARTBEAT_S
    """Seconds between trial heartbeats (a dead worker's trials are retried after 6 x this)."""

    def default_study(self) -> str:
        raise NotImplementedError

    def study_name(self) -> str:
        return self.study or self.default_study()

    def storage_url(self) -> str:
        if self.storage:
            return self.storage
        Path("runs/tuning").mkdir(parents=True, exist_ok=True)
        return f"sqlite:///runs/tuning/{self.study_name()}.db"

    def condition(
        self, purpose: str = "tune", episodes: int | None = None, seed: int | None = None
    ) -> Condition:
        """The episodes of a purpose: 'tune' (cfg.episodes, cfg.seed) unless told otherwise."""
        return Condition(
            vehicle=self.vehicle,
            task=self.task,
            dynamics=self.dynamics,
            dr_level=float(self.dr),
            purpose=purpose,
            seed=self.seed if seed is None else seed,
            episodes=self.episodes if episodes is None else episodes,
            steps=self.steps,
            dtype=self.dtype,
            device=self.device,
        )

    def check(self) -> None:
        """ValueError naming the field of a value no study can run with."""
        if not 0 <= self.seed <= 2**63 - 1:
            raise ValueError(f"seed must be in 0..2^63-1, got {self.seed}")
        if self.worker_index < 0 or self.heartbeat < 1:
            raise ValueError("worker_index must be >= 0 and heartbeat >= 1")
        for name in ("trials", "episodes", "batch", "steps", "threads"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not 0.0 <= self.dr < 1.0:
            raise ValueError(f"dr must be in [0, 1), got {self.dr}")
        self.condition()  # task, dynamics, dtype


def open_study(cfg: TuningConfig, seed_offset: int = 0) -> optuna.Study:
    return storage.open_study(
        cfg.study_name(), cfg.storage_url(), cfg.seed + seed_offset, cfg.heartbeat
    )


def scores(problem, param_sets: list[dict], condition: Condition) -> list[float]:
    """Mean average reward of each parameter set over the condition's episodes."""
    values = problem.rewards(param_sets, condition).double().mean(1).cpu().tolist()
    return [v if math.isfinite(v) else FAILED_SCORE for v in values]


def run_worker(problem, worker: int = 0, progress: bool = True) -> int:
    """Add trials to the study until it holds cfg.trials; returns the trials this worker ran.
    Worker w > 0 seeds its sampler with seed + w (workers must not propose identical points)."""
    cfg = problem.cfg
    torch.set_num_threads(cfg.threads)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = open_study(cfg, seed_offset=worker)
    condition = cfg.condition("tune")
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=cfg.trials,
            initial=min(storage.counted_trials(study), cfg.trials),
            unit="trial",
            desc=f"tune {cfg.study_name()}" + (f" [w{worker}]" if worker else ""),
        )
    heartbeat = storage.Heartbeat(study._storage, cfg.heartbeat)
    ran, waited = 0, None
    try:
        with storage.quiet_optuna():
            while True:
                optuna.storages.fail_stale_trials(study)  # a dead worker's trials: FAIL + retry
                waiting = len(
                    study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.WAITING,))
                )
                todo = min(cfg.batch, cfg.trials - storage.counted_trials(study) + waiting)
                if todo <= 0:
                    running = study.get_trials(
                        deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)
                    )
                    if not running:
                        break
                    # another worker's trials: they complete, or go stale and are retried here
                    waited = waited or time.monotonic()
                    if time.monotonic() - waited > 4 * storage.GRACE_PERIODS * cfg.heartbeat:
                        # a worker killed between ask and its first heartbeat leaves a RUNNING
                        # trial that never goes stale: do not wait for it forever
                        print(
                            f"tune: warning: trial(s) {[t.number for t in running]} still "
                            "RUNNING without a live worker's heartbeat; `--fail-stale` (with "
                            "no other worker running) marks them FAIL",
                            file=sys.stderr,
                        )
                        break
                    time.sleep(cfg.heartbeat)
                    continue
                waited = None
                trials = [study.ask() for _ in range(todo)]
                heartbeat.track(t._trial_id for t in trials)
                param_sets = [problem.space.suggest(t) for t in trials]
                for trial in trials:
                    trial.set_user_attr("worker", worker)
                for trial, value in zip(
                    trials, scores(problem, param_sets, condition), strict=True
                ):
                    study.tell(trial, value)
                heartbeat.untrack(t._trial_id for t in trials)
                ran += todo
                if bar is not None:
                    bar.update(todo)
                    bar.set_postfix(best=f"{study.best_value:.3f}")
    finally:
        heartbeat.close()
    if bar is not None:
        bar.close()
    return ran


def _worker_main(problem, worker: int, progress: bool):
    run_worker(problem, worker, progress)


def check_study_space(study: optuna.Study, space) -> None:
    """ValueError when the study already holds trials drawn from another search space: a
    resumed study would mix both (TPE would model one objective over two ranges)."""
    trial = next((t for t in study.get_trials(deepcopy=False) if t.distributions), None)
    diff = space.differences(trial.distributions) if trial is not None else []
    if diff:
        raise ValueError(
            f"study '{study.study_name}' holds trials of another search space "
            f"({'; '.join(diff)}): give --study NAME or another --storage to start a new "
            "study, or tune with the space it was run with"
        )


def tune(problem, workers: int = 1, progress: bool = True) -> optuna.Study:
    """Run (or resume) the problem's study with `workers` processes; returns the study.
    ValueError before any trial when the stored study was run with another search space."""
    cfg = problem.cfg
    check_study_space(open_study(cfg), problem.space)  # created once before the workers race
    first = cfg.worker_index * workers
    if workers <= 1:
        run_worker(problem, first, progress)
    else:
        ctx = mp.get_context("spawn")
        procs = [
            ctx.Process(target=_worker_main, args=(problem, first + w, progress and w == 0))
            for w in range(workers)
        ]
        for p in procs:
            p.start()
        for p in procs:
            p.join()
        bad = [p.exitcode for p in procs if p.exitcode != 0]
        if bad:
            raise RuntimeError(f"tuning worker(s) failed with exit code(s) {bad}")
    return open_study(cfg)
