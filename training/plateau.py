"""The campaign's stopping rule: train until the 'val' reward has plateaued, within a budget.

A run stops at its first validation where either

* plateau:  env-steps S >= min_env_steps and best(S) - best(2 S / 3) < gain, where best(s) is the
            best validation reward (mean over the 'val' episodes) at or before s env-steps: the
            best reward gained less than `gain` over the last third of the run; or
* cap:      S >= max_env_steps (reported as "cap reached while rising" when the gain over the
            last third is still >= `gain`).

Only 'val' episodes enter the rule, never 'eval' ones.
"""

import math
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class PlateauRule:
    min_env_steps: int = 100_000_000
    """No plateau is declared before this many env-steps."""
    max_env_steps: int = 200_000_000
    """The cap: the paper's budget (750 updates x 4096 envs x 64 steps ~ 197 M)."""
    gain: float = 0.05
    """Plateau when the best 'val' reward gained less than this over the last third."""

    def __post_init__(self):
        if not 0 < self.min_env_steps <= self.max_env_steps:
            raise ValueError(
                f"plateau rule needs 0 < min_env_steps <= max_env_steps, got "
                f"{self.min_env_steps}, {self.max_env_steps}"
            )
        if not self.gain > 0:
            raise ValueError(f"plateau rule 'gain' must be positive, got {self.gain}")

    def describe(self) -> str:
        return (
            f"stop at the first validation with S >= {self.min_env_steps / 1e6:.0f} M "
            f"env-steps where the best 'val' reward gained < {self.gain} over the last third "
            f"of S (best(S) - best(2S/3)), or at the cap S >= "
            f"{self.max_env_steps / 1e6:.0f} M"
        )


@dataclass(frozen=True)
class Verdict:
    state: str
    """'training', 'plateau' or 'cap'."""
    env_steps: int
    best: float
    """Best 'val' reward up to env_steps."""
    best_two_thirds: float
    """Best 'val' reward up to 2/3 of env_steps (-inf when no validation lies there)."""
    rising: bool
    """The gain over the last third is still >= the rule's gain."""

    @property
    def gain(self) -> float:
        return self.best - self.best_two_thirds

    @property
    def done(self) -> bool:
        return self.state != "training"

    def describe(self) -> str:
        head = {
            "training": "still training",
            "plateau": "plateau",
            "cap": "cap reached while rising" if self.rising else "cap reached",
        }
        gain = (
            f"{self.gain:+.3f}"
            if math.isfinite(self.best_two_thirds)
            else "not yet measured (no 'val' row in the first two thirds)"
        )
        return (
            f"{head[self.state]} at {self.env_steps / 1e6:.1f} M env-steps: best 'val' "
            f"{self.best:.3f}, gain over the last third {gain}"
        )

    def to_dict(self) -> dict:
        return {**asdict(self), "gain": self.gain, "summary": self.describe()}


def best_up_to(rows: list[dict], env_steps: float) -> float:
    values = [r["val_reward_mean"] for r in rows if r["env_steps"] <= env_steps]
    return max(values) if values else -math.inf


def judge(rows: list[dict], rule: PlateauRule) -> Verdict:
    """The rule's verdict at the last of ROWS (val.jsonl rows: env_steps, val_reward_mean)."""
    if not rows:
        return Verdict("training", 0, -math.inf, -math.inf, rising=True)
    steps = max(r["env_steps"] for r in rows)
    best, before = best_up_to(rows, steps), best_up_to(rows, 2 * steps / 3)
    rising = not best - before < rule.gain
    if steps >= rule.max_env_steps:
        state = "cap"
    elif steps >= rule.min_env_steps and not rising:
        state = "plateau"
    else:
        state = "training"
    return Verdict(state, steps, best, before, rising=rising)
