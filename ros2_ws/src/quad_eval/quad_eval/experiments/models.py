"""Model references of the experiments: which shipped file a SPEC name means, its hash, and the
command that trains (RL) or tunes (GC) it when it is missing."""

import hashlib
from dataclasses import dataclass
from pathlib import Path


class MissingModel(Exception):
    """A model an experiment needs is not shipped; str() is one line naming it and its command."""


@dataclass(frozen=True)
class ModelRef:
    """One controller of an experiment: SPEC label, kind, vehicle and shipped file NAME."""

    label: str
    """Name in tables, e.g. 'GC-Man-Liss-FF' or 'RL-EE'."""
    kind: str
    """'gc' or 'rl'."""
    vehicle: str
    """Vehicle name ('quadrotor' | 'aerial_manipulator')."""
    name: str
    """Shipped gain-set / policy NAME (file stem under config/<vehicle>/)."""
    task: str = "lissajous"
    """Task it was optimised on ('lissajous' | 'hover')."""
    dynamics: str = "simple"
    """Dynamics it was optimised under ('simple' | 'realistic')."""
    dr_level: float = 0.0
    """Domain randomisation level it was optimised at."""
    options: tuple = ()
    """Controller options applied to the shipped file, as (name, value) pairs, e.g.
    (('ff_derivatives', 'zero'),): the same gains with the authors' None rates."""
    made_by: str = ""
    """The command that produces the file when it is not the kind's usual one."""

    @property
    def key(self) -> str:
        """Unique within every experiment: '<vehicle>/<label>'."""
        return f"{self.vehicle}/{self.label}"

    @property
    def command(self) -> str:
        """The command that produces the file."""
        if self.made_by:
            return self.made_by
        if self.kind == "rl":
            return f"python training/train_rl.py --config {self.name}_{self.vehicle}"
        if self.name == "GC-Man":
            return (
                f"none (hand-tuned): restore ros2_ws/src/quad_gc/config/gains/{self.vehicle}/"
                "GC-Man.yaml"
            )
        return f"training/tune_all.sh {self.vehicle}/{self.name}"

    def path(self) -> Path:
        """The shipped file (the packages' own lookup), or MissingModel."""
        try:
            if self.kind == "gc":
                from quad_gc.gains import find_gains

                return find_gains(self.name, self.vehicle)
            from quad_rl.policy import resolve_policy_path

            return resolve_policy_path(self.name, self.vehicle)
        except FileNotFoundError:
            what = "gain set" if self.kind == "gc" else "policy"
            raise MissingModel(
                f"missing model {self.label}: {self.vehicle} {what} "
                f"'{self.name}' is not shipped; make it with: {self.command}"
            ) from None


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def provenance(models) -> tuple[dict, list]:
    """({vehicle/label: {kind, vehicle, name, file, sha256}} of the found models,
    [MissingModel] of the others)."""
    found, missing = {}, []
    for m in models:
        try:
            p = m.path()
        except MissingModel as exc:
            missing.append(exc)
            continue
        found[m.key] = {
            "kind": m.kind,
            "vehicle": m.vehicle,
            "name": m.name,
            "file": str(p),
            "sha256": sha256(p),
        }
        if m.options:
            found[m.key]["options"] = dict(m.options)
    return found, missing
