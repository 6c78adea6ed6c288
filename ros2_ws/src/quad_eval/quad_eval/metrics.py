"""Per-episode metrics from per-step errors (pure torch): average reward, position RMSE,
yaw RMSE, failure; and summaries over episodes (mean, std, median, IQR).

A failed episode's RMSE is undefined in every report (NaN; '-' or an empty cell in a table):
it is left out of the RMSE statistics and counted in the failures, while its reward (-100 per
step from the failure on) stays in the reward statistics. The per-episode tensors keep the
RMSE over the flown steps (what the parity checks compare); `reported_rmse` is the reported
value."""

import dataclasses
import math
from dataclasses import dataclass, field

import torch

from quad_eval.objective import (
    FAILURE_STEP_REWARD,
    REWARD_TERMS,
    ObjectiveConfig,
    StepErrors,
    accumulate_step,
    diverged,
    reward_rate,
    reward_terms,
)


class EpisodeAccumulator:
    """Accumulates, step by step, the metrics of N episodes of the same length.

    A step on or after divergence scores FAILURE_STEP_REWARD and no longer counts in the RMSEs.
    With keep_history, the per-step position error norm (m) and |yaw error| (rad) are kept."""

    def __init__(
        self,
        num: int,
        config: ObjectiveConfig,
        keep_history: bool = False,
        device=None,
        dtype=torch.float64,
        also_delta_p: tuple = (),
        keep_terms: bool = False,
    ):
        self.config = config
        kw = dict(device=device, dtype=dtype)
        self.reward_sum = torch.zeros(num, **kw)
        self.reward_sum_at = {float(d): torch.zeros(num, **kw) for d in also_delta_p}
        """The same reward at other position tolerances delta_p (same failure rule)."""
        self.terms_sum = (
            {
                float(d): torch.zeros(num, len(REWARD_TERMS), **kw)
                for d in (config.delta_p, *also_delta_p)
            }
            if keep_terms
            else None
        )
        """Per delta_p, the sum over flown steps of each term of r/dt (REWARD_TERMS)."""
        self.pos_sq_sum = torch.zeros(num, **kw)
        self.yaw_sq_sum = torch.zeros(num, **kw)
        self.flown = torch.zeros(num, **kw)
        self.steps = 0
        self.failed = torch.zeros(num, dtype=torch.bool, device=device)
        self.failed_step = torch.full((num,), -1, dtype=torch.long, device=device)
        self.history = [] if keep_history else None
        self._sums = dict(
            reward_sum=self.reward_sum,
            pos_sq_sum=self.pos_sq_sum,
            yaw_sq_sum=self.yaw_sq_sum,
            flown=self.flown,
            failed=self.failed,
            failed_step=self.failed_step,
        )

    def add(self, errors: StepErrors, failed_state: torch.Tensor | None = None) -> torch.Tensor:
        """Add one control step; returns the (N,) reward rate r/dt that step scored."""
        if (
            self.history is None
            and not self.reward_sum_at
            and self.terms_sum is None
            and self.reward_sum.dtype == torch.float64
        ):
            # the common case in one kernel launch (quad_eval.objective.accumulate_step)
            reward = accumulate_step(errors, failed_state, self.config, self.steps, self._sums)
            self.steps += 1
            return reward
        now_failed = diverged(errors)
        if failed_state is not None:
            now_failed |= failed_state
        new = now_failed & ~self.failed
        self.failed_step = torch.where(
            new, torch.full_like(self.failed_step, self.steps), self.failed_step
        )
        self.failed |= now_failed
        ok = ~self.failed
        reward = torch.where(
            ok,
            reward_rate(errors, self.config).to(self.reward_sum.dtype),
            torch.full_like(self.reward_sum, FAILURE_STEP_REWARD),
        )
        for d, total in self.reward_sum_at.items():
            total += torch.where(
                ok,
                reward_rate(errors, dataclasses.replace(self.config, delta_p=d)).to(total.dtype),
                torch.full_like(total, FAILURE_STEP_REWARD),
            )
        if self.terms_sum is not None:
            for d, total in self.terms_sum.items():
                terms = reward_terms(errors, dataclasses.replace(self.config, delta_p=d))
                total += torch.where(ok[:, None], terms.to(total.dtype), torch.zeros_like(total))
        pos_err = errors.position.norm(dim=1).to(self.reward_sum.dtype)
        yaw_err = errors.yaw.abs().to(self.reward_sum.dtype)
        self.reward_sum += reward
        zero = torch.zeros_like(pos_err)
        self.pos_sq_sum += torch.where(ok, pos_err.square(), zero)
        self.yaw_sq_sum += torch.where(ok, yaw_err.square(), zero)
        self.flown += ok.to(self.flown.dtype)
        self.steps += 1
        if self.history is not None:
            nan = torch.full_like(pos_err, float("nan"))
            self.history.append(
                torch.stack((torch.where(ok, pos_err, nan), torch.where(ok, yaw_err, nan)), 1)
            )
        return reward

    def result(self) -> "EpisodeMetrics":
        flown = self.flown.clamp(min=1)
        history = torch.stack(self.history, 1) if self.history else None
        return EpisodeMetrics(
            reward=self.reward_sum / max(self.steps, 1),
            pos_rmse=(self.pos_sq_sum / flown).sqrt(),
            yaw_rmse=(self.yaw_sq_sum / flown).sqrt(),
            failed=self.failed.clone(),
            error_history=history,
            reward_at={d: total / max(self.steps, 1) for d, total in self.reward_sum_at.items()},
            reward_terms={
                d: total / max(self.steps, 1) for d, total in (self.terms_sum or {}).items()
            },
        )


@dataclass(frozen=True)
class EpisodeMetrics:
    reward: torch.Tensor
    """(N,) average reward (mean of r/dt over control steps; max 15)."""
    pos_rmse: torch.Tensor
    """(N,) position RMSE of the tracked point over the flown steps, m (of a failed episode:
    not a reported value, see reported_rmse)."""
    yaw_rmse: torch.Tensor
    """(N,) yaw RMSE over the flown steps, rad (as pos_rmse)."""
    failed: torch.Tensor
    """(N,) bool, diverged."""
    error_history: torch.Tensor | None = None
    """(N, T, 2) per-step |position error| (m) and |yaw error| (rad); NaN after failure."""
    reward_at: dict = field(default_factory=dict)
    """{delta_p: (N,) average reward} at other position tolerances than the objective's (the
    RMSEs and failures do not depend on delta_p)."""
    reward_terms: dict = field(default_factory=dict)
    """{delta_p: (N, 4)} each term of r/dt (REWARD_TERMS) summed over the flown steps and
    divided by the episode's steps (the failure steps' -100 is not in any term)."""


RMSE_KEYS = ("pos_rmse", "yaw_rmse")


def reported_rmse(metrics: EpisodeMetrics, name: str) -> torch.Tensor:
    """(N,) float64 RMSE `name` as reported: NaN for a failed episode (undefined)."""
    x = getattr(metrics, name).double().cpu()
    return torch.where(metrics.failed.cpu(), torch.full_like(x, math.nan), x)


def mean_rmse(metrics: EpisodeMetrics, name: str) -> float:
    """Mean RMSE over the episodes that did not fail (NaN when every episode failed)."""
    x = reported_rmse(metrics, name)
    x = x[~torch.isnan(x)]
    return float(x.mean()) if x.numel() else math.nan


def summarize(metrics: EpisodeMetrics) -> dict:
    """Summary over episodes: mean/std/median/IQR of the reward (every episode) and of the
    RMSEs (the episodes that did not fail: NaN when none), failures."""
    out = {"episodes": int(metrics.reward.numel()), "failures": int(metrics.failed.sum())}
    for name in ("reward", *RMSE_KEYS):
        if name == "reward":
            x = metrics.reward.double().cpu()
        else:
            x = reported_rmse(metrics, name)
            x = x[~torch.isnan(x)]
        if not x.numel():
            out |= {
                f"{name}_mean": math.nan,
                f"{name}_std": math.nan,
                f"{name}_median": math.nan,
                f"{name}_iqr": [math.nan, math.nan],
            }
            continue
        q = torch.quantile(x, torch.tensor([0.25, 0.5, 0.75], dtype=torch.float64))
        out[f"{name}_mean"] = float(x.mean())
        out[f"{name}_std"] = float(x.std(unbiased=False))
        out[f"{name}_median"] = float(q[1])
        out[f"{name}_iqr"] = [float(q[0]), float(q[2])]
    for d, reward in metrics.reward_at.items():
        out.setdefault("reward_mean_at", {})[f"{d:g}"] = float(reward.double().mean())
    return out


def histories_agree(
    a: torch.Tensor, b: torch.Tensor, rtol: float, atol: float = 1e-10
) -> torch.Tensor:
    """(N, T) bool: per-step error histories a, b (N, T, 2; m, rad) equal to rtol relative to
    b plus atol (m, rad; for errors passing through 0); NaN (after a failure) agrees with NaN."""
    close = (a - b).abs() <= rtol * b.abs() + atol
    return (close | (a.isnan() & b.isnan())).all(-1)


def agreeing_prefix(
    a: torch.Tensor, b: torch.Tensor, rtol: float, atol: float = 1e-10
) -> torch.Tensor:
    """(N,) control steps from each episode's start over which histories a and b agree
    (histories_agree) at every step."""
    return histories_agree(a, b, rtol, atol).int().cummin(1).values.sum(1)
