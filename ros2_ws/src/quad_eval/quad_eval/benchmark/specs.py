"""What a benchmark runs: the controllers given as `--controllers` (kind, gain set / policy /
factory, a unique label each) and the node that publishes a task's reference."""

from dataclasses import dataclass
from pathlib import Path

from quad_eval.benchmark import BenchmarkError

DEFAULT_GAINS = "GC-Opt-Liss-FF"
DEFAULT_POLICY = "RL-Opt-Liss-FF"


@dataclass
class ControllerSpec:
    """One controller of a run: which node runs it, with which parameter, under which label."""

    kind: str
    """'gc', 'rl' or 'factory'."""
    source: str
    label: str

    @property
    def node(self) -> str:
        return {"gc": "gc_node", "rl": "policy_node", "factory": "controller_node"}[self.kind]

    def params(self) -> dict:
        """The node's parameters; a factory's parameter file travels as an absolute path."""
        if self.kind == "factory":
            from quad_sim.controller_factory import parse_source

            spec, file = parse_source(self.source)
            return {"factory": spec or "", "params_file": str(Path(file).resolve()) if file else ""}
        key = {"gc": "gains", "rl": "policy"}[self.kind]
        return {key: self.source}


FACTORY_FORMS = "factory:MODULE:FUNCTION[=PARAMS.yaml] or factory:PARAMS.yaml"


def factory_label(source: str) -> str:
    """A factory's label: its parameter file's name without .yaml, else its FUNCTION."""
    from quad_sim.controller_factory import parse_source

    spec, file = parse_source(source)
    return Path(file).stem if file else spec.split(":")[-1]


def parse_controllers(text: str, gains: str, policy: str) -> list[ControllerSpec]:
    """--controllers 'gc[:GAINS],rl[:POLICY],factory:MODULE:FUNCTION[=PARAMS.yaml],
    factory:PARAMS.yaml,...' (a bare gc / rl takes --gains / --policy; a factory's parameter
    file gives its params, quad_sim.controller_factory); a label given twice becomes
    'label#2'."""
    from quad_sim.controller_factory import FactoryError, parse_source

    specs = []
    for item in [s.strip() for s in text.split(",") if s.strip()]:
        kind, _, source = item.partition(":")
        if kind not in ("gc", "rl", "factory"):
            raise BenchmarkError(
                f"unknown controller kind '{kind}' in --controllers "
                f"'{text}': use gc[:GAINS], rl[:POLICY] or {FACTORY_FORMS}"
            )
        if kind == "factory":
            try:
                spec, _ = parse_source(source)
            except FactoryError as exc:
                raise BenchmarkError(str(exc)) from None
            if spec is not None and ":" not in spec:
                raise BenchmarkError(f"factory controller needs {FACTORY_FORMS}, got '{item}'")
        source = source or (gains if kind == "gc" else policy)
        label = source if kind != "factory" else factory_label(source)
        base, n = label, 2
        while any(s.label == label for s in specs):
            label, n = f"{base}#{n}", n + 1
        specs.append(ControllerSpec(kind, source, label))
    if not specs:
        raise BenchmarkError("--controllers names no controller")
    return specs


def reference_node(task: str) -> str:
    """The node that publishes `reference` for a task: trajectory_node, or ball_node for ball
    catching ('ball-<T>'; a malformed one is refused before anything starts)."""
    from quad_sim.ball import parse_task

    try:
        return "trajectory_node" if parse_task(task) is None else "ball_node"
    except ValueError as exc:
        raise BenchmarkError(str(exc)) from None
