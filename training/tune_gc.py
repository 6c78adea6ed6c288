"""Tune the geometric controller's gains with Optuna TPE on the task objective (SPEC.md).

    python -m training.tune_gc --task lissajous --vehicle quadrotor --mode ff \
        --trials 250 --episodes 256 --seed 0 --out runs/tuning/GC-Opt-Liss-FF.yaml

The GC is one client of the generic tuning loop (training/tuning.py: the 'tune' episodes, trial
budget, TPE sampler and seed, the 'val' choice of the best, the RDB storage that resumes and is
shared by `--workers` processes or machines, the held-out 'eval' metrics); `--trials` is the
total the study should reach. Its search space is the published gain ranges of the mode
(quad_gc.gains), and every trial of a batch (`--batch`) is scored in ONE batched rollout (each
vehicle carries the gains of its trial), which amortises the per-step cost of the simulator.
With one worker and a fixed --seed the study is reproducible. The chosen gains are written as a
gain file (the GC's parameter file) with the study, trial, objective, command line, commit and
held-out metrics. The options are TuneConfig's and RunOptions' fields (training/tuning_cli.py).
"""

import os
import shlex
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import optuna

from quad_eval.evaluation import Condition, evaluate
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
from training import optuna_storage, trial_selection, tuning
from training.optuna_storage import HEARTBEAT_S, check_storage_url, make_storage  # noqa: F401
from training.search_space import SearchSpace
from training.trial_selection import EVAL_EPISODES, VAL_EPISODES, VAL_TOP_K
from training.tuning import MODE_LABELS, TASK_LABELS, TuningConfig
from training.tuning_cli import TunerCLI, check_writable, run_tuning, summary_line  # noqa: F401

PID_STYLE_LABELS = {"project": "", "authors": "-Authors"}


@dataclass(frozen=True)
class TuneConfig(TuningConfig):
    """A GC-Opt study: the tuning episodes and budget (TuningConfig) and which GC is tuned."""

    mode: str = field(default="ff", metadata={"choices": MODES})
    """Reference information: ff (horizon feedforward), none (g, g' only) or pid (integral)."""
    ff_derivatives: str = field(default="full", metadata={"choices": FF_DERIVATIVES})
    """What the GC's w_d, dw_d differentiate: 'full' (the desired force with its feedback
    terms), 'reference' (the reference alone) or 'zero' (w_d = dw_d = 0)."""
    pid_style: str = field(default="project", metadata={"choices": PID_STYLES})
    """Integrals of mode 'pid': 'project' (position, anti-windup) or 'authors' (position and
    attitude, no anti-windup; also searches ki_R_xy, ki_R_z)."""
    range_scale: float = 1.0
    """Factor on every upper bound of the search ranges (1 = the published ranges)."""

    def default_study(self) -> str:
        name = default_name(self) + f"-{self.vehicle}-s{self.seed}-n{self.episodes}"
        return name + (f"-range{self.range_scale:g}" if self.range_scale != 1.0 else "")

    def check(self) -> None:
        super().check()
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got '{self.mode}'")
        if self.pid_style != "project" and self.mode != "pid":
            raise ValueError(f"pid_style '{self.pid_style}' needs mode 'pid', got '{self.mode}'")
        if not (self.range_scale > 0 and self.range_scale < float("inf")):
            raise ValueError(f"range_scale must be a positive number, got {self.range_scale}")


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


def search_ranges(
    mode: str, range_scale: float = 1.0, pid_style: str = "project"
) -> dict[str, tuple[float, float]]:
    """{gain: (low, high)} searched for a mode (and pid_style); every upper bound times
    range_scale."""
    ranges = {**SEARCH_RANGES, **INTEGRAL_SEARCH_RANGES, **ATTITUDE_INTEGRAL_SEARCH_RANGES}
    return {
        k: (ranges[k][0], ranges[k][1] * range_scale) for k in tuned_gain_names(mode, pid_style)
    }


def search_space(cfg: TuneConfig) -> SearchSpace:
    """The GC's declared search space: linear real ranges, in the gain-file order."""
    return SearchSpace.from_ranges(search_ranges(cfg.mode, cfg.range_scale, cfg.pid_style))


class GainProblem:
    """The GC's tuning problem (training/tuning.py): a trial's parameters are a GainSet, and
    every set of a batch flies in ONE rollout (set i, episode j at row i * episodes + j)."""

    def __init__(self, cfg: TuneConfig):
        self.cfg = cfg
        self.space = search_space(cfg)

    def gain_set(self, values, **kw) -> GainSet:
        if isinstance(values, GainSet):
            return values
        return GainSet(
            **{k: float(v) for k, v in values.items()},
            mode=self.cfg.mode,
            ff_derivatives=self.cfg.ff_derivatives,
            pid_style=self.cfg.pid_style,
            vehicle=self.cfg.vehicle,
            **kw,
        )

    def metrics_of(self, sets: list, condition: Condition):
        """Per-episode metrics of every set (GainSet or {gain: value}), one batched rollout."""
        sets = [self.gain_set(s) for s in sets]
        cfg = self.cfg
        gains = gain_tensors(
            sets, repeat=condition.episodes, device=cfg.device, dtype=condition.torch_dtype
        )
        ctrl = GeometricController(
            gains,
            condition.vehicle_params,
            mode=cfg.mode,
            device=cfg.device,
            dtype=condition.torch_dtype,
            ff_derivatives=cfg.ff_derivatives,
            pid_style=cfg.pid_style,
        )
        return evaluate(ctrl, condition, repeats=len(sets)).metrics

    def rewards(self, param_sets: list, condition: Condition):
        return self.metrics_of(param_sets, condition).reward.view(
            len(param_sets), condition.episodes
        )

    def metrics(self, params, condition: Condition):
        return self.metrics_of([params], condition)


def open_study(cfg: TuneConfig, seed_offset: int = 0) -> optuna.Study:
    return tuning.open_study(cfg, seed_offset)


def fail_stale_trials(cfg: TuneConfig) -> int:
    """Mark the study's RUNNING/WAITING trials FAIL (left by a killed run); see
    training.optuna_storage.fail_stale_trials."""
    return optuna_storage.fail_stale_trials(open_study(cfg))


def tune(cfg: TuneConfig, workers: int = 1, progress: bool = True) -> optuna.Study:
    """Run (or resume) the GC study of CFG with `workers` processes; returns the study."""
    cfg.check()
    return tuning.tune(GainProblem(cfg), workers, progress)


def held_out_metrics(
    cfg: TuneConfig, gains: GainSet, episodes: int = EVAL_EPISODES, seed: int = 0
) -> dict:
    """Summary of GAINS on `episodes` 'eval' episodes (seed) under CFG's conditions."""
    return trial_selection.held_out(GainProblem(cfg), gains, episodes, seed)


def gain_file(cfg: TuneConfig, params: dict, metadata: dict, name: str | None = None) -> GainSet:
    """The shipped set: PARAMS with the GC's description ahead of the tuning METADATA."""
    head = {
        "task": cfg.task,
        "vehicle": cfg.vehicle,
        "dynamics": cfg.dynamics,
        "dr": cfg.dr,
        "mode": cfg.mode,
        "ff_derivatives": cfg.ff_derivatives,
        **({"pid_style": cfg.pid_style} if cfg.mode == "pid" else {}),
        "optimisation": "Opt (Optuna TPE)",
        "search_ranges": {
            k: list(v) for k, v in search_ranges(cfg.mode, cfg.range_scale, cfg.pid_style).items()
        },
    }
    return GainProblem(cfg).gain_set(
        params, name=name or default_name(cfg), metadata={**head, **metadata}
    )


def best_gain_set(
    cfg: TuneConfig,
    study: optuna.Study,
    command: str,
    name: str | None = None,
    elapsed_s: float | None = None,
    eval_episodes: int = EVAL_EPISODES,
    val_episodes: int = VAL_EPISODES,
    top_k: int = VAL_TOP_K,
) -> GainSet:
    """The shipped set of a tuned STUDY: the best of the top_k trials on 'val', with its
    provenance and its metrics on eval_episodes 'eval' episodes (seed 0; 0: none). ELAPSED_S:
    the invocation's wall time so far (the recorded one runs on to the choice)."""
    started = None if elapsed_s is None else time.monotonic() - elapsed_s
    params, metadata = trial_selection.choose_trial(
        GainProblem(cfg), study, command, top_k, val_episodes, eval_episodes, started
    )
    return gain_file(cfg, params, metadata, name)


CLI = TunerCLI(TuneConfig, __doc__.split("\n\n")[0], "training.tune_gc")


def parse_args(argv=None):
    """(TuneConfig, RunOptions) of the command line; bad values exit 2 with one line."""
    cfg, run, _ = CLI.parse(argv)
    return cfg, run


def main(argv=None) -> int:
    cfg, run = parse_args(argv)
    command = "python -m training.tune_gc " + shlex.join(sys.argv[1:] if argv is None else argv)
    outcome = run_tuning(GainProblem(cfg), run, command)
    gains = gain_file(cfg, outcome.params, outcome.metadata, run.name)
    out = Path(run.out or f"runs/tuning/{gains.name}.yaml")
    save_gains(gains, out, header=f"{gains.name}: produced by\n  {command}")
    print(summary_line(gains.metadata, out))
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.exit(main())
