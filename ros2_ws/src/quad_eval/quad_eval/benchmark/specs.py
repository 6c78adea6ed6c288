"""What a benchmark runs: the controllers given as `--controllers` (kind, gain set / policy /
factory, a unique label each) and the node that publishes a task's reference."""

from dataclasses import dataclass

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
        key = {"gc": "gains", "rl": "policy", "factory": "factory"}[self.kind]
        return {key: self.source}


def parse_controllers(text: str, gains: str, policy: str) -> list[ControllerSpec]:
    """--controllers 'gc[:GAINS],rl[:POLICY],factory:MODULE:FUNCTION,...' (a bare gc / rl takes
    --gains / --policy); a label given twice becomes 'label#2'."""
    specs = []
    for item in [s.strip() for s in text.split(",") if s.strip()]:
        kind, _, source = item.partition(":")
        if kind not in ("gc", "rl", "factory"):
            raise BenchmarkError(f"unknown controller kind '{kind}' in --controllers "
                                 f"'{text}': use gc[:GAINS], rl[:POLICY] or factory:MODULE:FUNC")
        if kind == "factory" and ":" not in source:
            raise BenchmarkError(
                f"factory controller needs 'factory:MODULE:FUNCTION', got '{item}'")
        source = source or (gains if kind == "gc" else policy)
        label = source if kind != "factory" else source.split(":")[-1]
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
