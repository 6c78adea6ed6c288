"""`experiments --controllers A,B,...`: any controllers (a factory with its parameter file, a
shipped gain set or policy) on one vehicle and task, on the same 'eval' episodes, with the
paired statistics of the first against each of the others (the experiments' report machinery:
table, stats.csv, sentences).

    ros2 run quad_eval experiments --vehicle quadrotor --task lissajous --episodes 1000 \\
        --controllers factory:examples.cascaded_pid:make_controller=PID.yaml,gc:GC-Opt-Liss-FF,\\
    rl:RL-Opt-Liss-FF
"""

import importlib.util
from dataclasses import dataclass
from pathlib import Path

from quad_eval.experiments.models import MissingModel, ModelRef
from quad_eval.experiments.registry import Comparison, Experiment, Setting

NAME = "compare"


@dataclass(frozen=True)
class FactoryModel(ModelRef):
    """A factory controller: `name` is its source (quad_sim.controller_factory.parse_source);
    its file is the parameter file, or the factory's module without one."""

    @property
    def command(self) -> str:
        return (
            f"python -m training.tune --controller factory:{self.name} ... (docs/"
            "your_controller.md)"
        )

    def path(self) -> Path:
        from quad_sim.controller_factory import parse_source

        spec, file = parse_source(self.name)
        if file:
            if not Path(file).is_file():
                raise MissingModel(
                    f"missing model {self.label}: parameter file '{file}' does "
                    f"not exist; make it with: {self.command}"
                )
            return Path(file).resolve()
        module = spec.partition(":")[0]
        found = importlib.util.find_spec(module)
        if found is None or not found.origin:
            raise MissingModel(f"missing model {self.label}: no module '{module}'")
        return Path(found.origin)


def compare_models(text: str, vehicle: str) -> list[ModelRef]:
    """The models of --controllers (gc:NAME, rl:NAME or a factory item, benchmark.specs'
    syntax; gc and rl need their NAME here) with the benchmark's labels."""
    from quad_eval.benchmark import BenchmarkError
    from quad_eval.benchmark.specs import parse_controllers

    try:
        specs = parse_controllers(text, "", "")
    except BenchmarkError as exc:
        raise ValueError(f"--controllers: {exc}") from None
    models = []
    for s in specs:
        if not s.source:
            raise ValueError(f"--controllers: '{s.kind}' needs its NAME here ({s.kind}:NAME)")
        cls = FactoryModel if s.kind == "factory" else ModelRef
        models.append(cls(s.label, s.kind, vehicle, s.source))
    if len(models) < 2:
        raise ValueError("--controllers: name at least two controllers to compare")
    return models


def compare_experiment(
    text: str, vehicle: str = "quadrotor", task: str = "lissajous"
) -> Experiment:
    """The experiment 'compare': every controller of TEXT on (vehicle, task, simple dynamics,
    no DR); the first compared with each of the others."""
    if task not in ("lissajous", "hover"):
        raise ValueError(f"--task must be lissajous or hover, got '{task}'")
    models = compare_models(text, vehicle)
    cond = Setting(vehicle, task)
    first = models[0]
    return Experiment(
        NAME,
        f"{first.label} against {', '.join(m.label for m in models[1:])}",
        f"The controllers given with --controllers on {cond.name}, on the same 'eval' "
        "episodes; paired comparisons of the first with each of the others.",
        tuple((m, cond) for m in models),
        tuple(
            Comparison((first, cond), (m, cond), f"{first.label} vs {m.label}") for m in models[1:]
        ),
    )
