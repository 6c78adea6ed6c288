"""A controller's declared search space: the parameters a tuner may set, each with its range,
scale (linear or log) and type (real or integer), from code or a YAML file.

    parameters:
      kp_xy: {low: 0.0, high: 30.0}
      tau:   {low: 0.005, high: 0.5, log: true}
      horizon: {low: 1, high: 10, integer: true}

`suggest(trial)` asks an Optuna trial for one value of each, in the declared order.
"""

import math
from dataclasses import dataclass
from pathlib import Path

from quad_sim.yaml_files import load_yaml_file


@dataclass(frozen=True)
class Parameter:
    name: str
    low: float
    high: float
    log: bool = False
    """Sample on a log scale (low must be > 0)."""
    integer: bool = False

    def __post_init__(self):
        where = f"search space parameter '{self.name}'"
        for key in ("low", "high"):
            value = getattr(self, key)
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
            ):
                raise ValueError(f"{where}: '{key}' must be a finite number, got {value!r}")
        if self.low > self.high:
            raise ValueError(f"{where}: low {self.low} > high {self.high}")
        if self.log and self.low <= 0:
            raise ValueError(f"{where}: a log range needs low > 0, got {self.low}")
        if self.integer and (self.low != int(self.low) or self.high != int(self.high)):
            raise ValueError(
                f"{where}: an integer range needs whole bounds, got [{self.low}, {self.high}]"
            )

    def distribution(self):
        """The Optuna distribution this parameter is suggested from."""
        from optuna.distributions import FloatDistribution, IntDistribution

        if self.integer:
            return IntDistribution(int(self.low), int(self.high), log=self.log)
        return FloatDistribution(float(self.low), float(self.high), log=self.log)

    def suggest(self, trial):
        if self.integer:
            return trial.suggest_int(self.name, int(self.low), int(self.high), log=self.log)
        return trial.suggest_float(self.name, float(self.low), float(self.high), log=self.log)


@dataclass(frozen=True)
class SearchSpace:
    parameters: tuple

    def __post_init__(self):
        names = [p.name for p in self.parameters]
        if not names:
            raise ValueError("a search space needs at least one parameter")
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"search space: parameter(s) {dup} declared twice")

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.parameters]

    def suggest(self, trial) -> dict:
        """{name: value} for one Optuna trial."""
        return {p.name: p.suggest(trial) for p in self.parameters}

    def differences(self, distributions: dict) -> list[str]:
        """How {name: Optuna distribution} (a stored trial's) differs from this space, one
        text per parameter; [] when they are the same."""
        ours = {p.name: p.distribution() for p in self.parameters}
        out = [f"{n}: not in this space" for n in distributions if n not in ours]
        for name, dist in ours.items():
            theirs = distributions.get(name)
            if theirs is None:
                out.append(f"{name}: not in the study")
            elif theirs != dist:
                out.append(f"{name}: {_range(theirs)} in the study, {_range(dist)} here")
        return out

    def scaled(self, factor: float) -> "SearchSpace":
        """Every upper bound times FACTOR (e.g. the wide-range ablation)."""
        return SearchSpace(
            tuple(
                Parameter(p.name, p.low, p.high * factor, p.log, p.integer) for p in self.parameters
            )
        )

    @staticmethod
    def from_ranges(ranges: dict) -> "SearchSpace":
        """From {name: (low, high)} linear real ranges."""
        return SearchSpace(
            tuple(Parameter(n, float(lo), float(hi)) for n, (lo, hi) in ranges.items())
        )

    @staticmethod
    def from_dict(data, source: str = "search space") -> "SearchSpace":
        if not isinstance(data, dict) or not isinstance(data.get("parameters"), dict):
            raise ValueError(
                f"{source}: expected a mapping 'parameters: {{NAME: {{low: .., high: ..}}}}}}}}'"
            )
        out = []
        for name, spec in data["parameters"].items():
            if not isinstance(spec, dict):
                raise ValueError(
                    f"{source}: parameter '{name}' must be a mapping with low "
                    f"and high, got {spec!r}"
                )
            unknown = set(spec) - {"low", "high", "log", "integer"}
            missing = {"low", "high"} - set(spec)
            if unknown or missing:
                raise ValueError(
                    f"{source}: parameter '{name}': "
                    + (
                        f"unknown key(s) {sorted(unknown)}"
                        if unknown
                        else f"missing {sorted(missing)}"
                    )
                )
            try:
                out.append(
                    Parameter(
                        str(name),
                        spec["low"],
                        spec["high"],
                        bool(spec.get("log", False)),
                        bool(spec.get("integer", False)),
                    )
                )
            except ValueError as exc:
                raise ValueError(f"{source}: {exc}") from None
        return SearchSpace(tuple(out))

    @staticmethod
    def load(path: str | Path) -> "SearchSpace":
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"search space file '{path}' does not exist")
        return SearchSpace.from_dict(
            load_yaml_file(path, "search space file"), f"search space file '{path}'"
        )

    def to_dict(self) -> dict:
        return {
            "parameters": {
                p.name: {"low": p.low, "high": p.high, "log": p.log, "integer": p.integer}
                for p in self.parameters
            }
        }


def _range(dist) -> str:
    low, high = getattr(dist, "low", "?"), getattr(dist, "high", "?")
    return f"[{low}, {high}]" + (" log" if getattr(dist, "log", False) else "")


def midpoint(space: SearchSpace) -> dict:
    """{name: the middle of its range} (geometric middle on a log scale, rounded for an
    integer): a valid set of values, e.g. to check a factory before any trial runs."""
    out = {}
    for p in space.parameters:
        mid = math.sqrt(p.low * p.high) if p.log else 0.5 * (p.low + p.high)
        out[p.name] = round(mid) if p.integer else float(mid)
    return out
