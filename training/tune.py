"""Tune any controller's declared parameters on the task objective, exactly as GC-Opt is tuned.

    python -m training.tune --controller factory:examples.cascaded_pid:make_controller \\
        --space examples/cascaded_pid_space.yaml --vehicle quadrotor --task lissajous \\
        --trials 250 --episodes 256 --seed 0 --out runs/tuning/cascaded_pid-Opt-Liss.yaml

The controller is a factory (quad_sim.controller_factory): FUNCTION(vehicle, dtype, device,
**params) -> Controller. --space is its declared search space (training/search_space.py: each
parameter's range, log or linear, integer or real). The tuning loop is the GC's
(training/tuning.py): the same 'tune' episodes, trial budget, TPE sampler and seed, the 'val'
choice among the best trials, the RDB storage that resumes and is shared by --workers, and the
held-out 'eval' metrics. Every trial flies the episodes in one batched rollout of its own
controller. --mode, when given, is passed to the factory as its `mode` parameter.

Writes a parameter file (quad_sim.controller_factory.write_params_file):

    factory: MODULE:FUNCTION
    params: {NAME: VALUE, ...}       # the chosen trial (and mode)
    metadata: {study, trial, objective, val_rewards, command, commit, wall_time_s, eval, ...}

which `--controllers factory:MODULE:FUNCTION=PARAMS.yaml` runs in benchmark, evaluate and the
experiments (and the controller node as params_file:=PARAMS.yaml).
"""

import os
import shlex
import sys
from dataclasses import dataclass
from pathlib import Path

import torch

from quad_eval.evaluation import Condition, evaluate
from quad_sim.controller_factory import (
    build_factory_controller,
    check_params,
    import_factory,
    write_params_file,
)
from training.search_space import SearchSpace, midpoint
from training.tuning import MODE_LABELS, TASK_LABELS, TuningConfig
from training.tuning_cli import TunerCLI, run_tuning, summary_line


@dataclass(frozen=True)
class FactoryTuneConfig(TuningConfig):
    """A study of a factory controller: the tuning episodes and budget (TuningConfig), the
    controller and its search space."""

    controller: str = ""
    """The controller: factory:MODULE:FUNCTION (or MODULE:FUNCTION)."""
    space: str = ""
    """Its search space, a YAML file (training/search_space.py)."""
    mode: str | None = None
    """Reference-information label passed to the factory as `mode` (none: not passed)."""

    @property
    def factory(self) -> str:
        """MODULE:FUNCTION."""
        return self.controller.removeprefix("factory:")

    def label(self) -> str:
        """<module>-Opt-<Liss|Hover>[-<FF|None|PID|mode>][-DR20][-Realistic]: the default set
        name (e.g. cascaded_pid-Opt-Liss-FF)."""
        name = f"{self.factory.split(':')[0].rsplit('.', 1)[-1]}-Opt-{TASK_LABELS[self.task]}"
        if self.mode:
            name += f"-{MODE_LABELS.get(self.mode, self.mode)}"
        if self.dr > 0:
            name += f"-DR{round(self.dr * 100)}"
        return name + ("-Realistic" if self.dynamics == "realistic" else "")

    def default_study(self) -> str:
        return f"{self.label()}-{self.vehicle}-s{self.seed}-n{self.episodes}"

    def check(self) -> None:
        super().check()
        if not self.controller:
            raise ValueError("controller is required (factory:MODULE:FUNCTION)")
        if not self.space:
            raise ValueError("space is required (a search space YAML file)")


class FactoryProblem:
    """A factory controller's tuning problem (training/tuning.py); pickles as its config."""

    def __init__(self, cfg: FactoryTuneConfig):
        self.cfg = cfg
        self.space = SearchSpace.load(cfg.space)

    def params(self, values: dict) -> dict:
        """The factory's keyword arguments for a trial's VALUES (plus mode when given)."""
        return {**({"mode": self.cfg.mode} if self.cfg.mode else {}), **values}

    def controller(self, values: dict, condition: Condition):
        return build_factory_controller(
            self.cfg.factory,
            condition.vehicle_params,
            condition.torch_dtype,
            self.cfg.device,
            self.params(values),
        )

    def metrics(self, values: dict, condition: Condition):
        return evaluate(self.controller(values, condition), condition).metrics

    def rewards(self, param_sets: list, condition: Condition) -> torch.Tensor:
        return torch.stack([self.metrics(v, condition).reward for v in param_sets])

    def check(self) -> None:
        """FactoryError before any trial: the factory imports, accepts every parameter of the
        space (its signature), and returns a Controller (built once at the space's middle)."""
        check_params(import_factory(self.cfg.factory), self.params(midpoint(self.space)))
        self.controller(midpoint(self.space), self.cfg.condition("tune", 1))


def _check(cfg: FactoryTuneConfig) -> None:
    try:
        FactoryProblem(cfg).check()
    except FileNotFoundError as exc:
        raise ValueError(f"--space: {exc}") from None


CLI = TunerCLI(FactoryTuneConfig, __doc__.split("\n\n")[0], "training.tune")


def parse_args(argv=None):
    """(FactoryTuneConfig, RunOptions) of the command line; bad input exits 2 with one line
    (an unknown parameter, low > high, a factory that returns no Controller, a missing
    module or function) before any trial runs."""
    cfg, run, _ = CLI.parse(argv, extra_check=_check)
    return cfg, run


def main(argv=None) -> int:
    cfg, run = parse_args(argv)
    command = "python -m training.tune " + shlex.join(sys.argv[1:] if argv is None else argv)
    problem = FactoryProblem(cfg)
    outcome = run_tuning(problem, run, command)
    name = run.name or cfg.label()
    metadata = {
        "name": name,
        "controller": f"factory:{cfg.factory}",
        "task": cfg.task,
        "vehicle": cfg.vehicle,
        "dynamics": cfg.dynamics,
        "dr": cfg.dr,
        "mode": cfg.mode,
        "optimisation": "Opt (Optuna TPE)",
        "search_space": problem.space.to_dict()["parameters"],
        **outcome.metadata,
    }
    out = Path(run.out or f"runs/tuning/{name}.yaml")
    write_params_file(out, cfg.factory, problem.params(outcome.params), metadata)
    print(summary_line(metadata, out))
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.exit(main())
