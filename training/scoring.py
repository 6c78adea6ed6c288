"""Scoring a GC set or a policy through quad_eval.evaluation: the episodes a training config
validates on, and the held-out conditions a shipped model's metadata records (library code
that the bench reports and the re-measuring tools share)."""

from pathlib import Path

from quad_eval.controllers import build_controller
from quad_eval.evaluation import Condition, evaluate
from quad_eval.objective import ObjectiveConfig
from training.policy_export import condition as train_condition
from training.train_config import TrainConfig, config_from_dict


def recorded_condition(
    record: dict, vehicle: str, kernel: str = "squared", dtype: str = "float32"
) -> Condition:
    """The Condition of a held-out summary recorded in a gain or policy file (`metadata.eval`:
    task, dynamics, DR level as 'dr_level' or the gain files' 'dr', purpose, seed, episodes,
    delta_p), in DTYPE."""
    try:
        dr = record["dr_level"] if "dr_level" in record else record["dr"]
        return Condition(
            vehicle,
            record["task"],
            record["dynamics"],
            float(dr or 0.0),
            record["purpose"],
            int(record["seed"]),
            int(record["episodes"]),
            objective=ObjectiveConfig(delta_p=float(record["delta_p"]), kernel=kernel),
            dtype=dtype,
        )
    except KeyError as exc:
        raise ValueError(f"held-out record lacks {exc.args[0]!r}: {sorted(record)}") from None


def gains_records(metadata: dict) -> dict:
    """{(task, dtype): record} of a gain file's held-out summaries (`eval`, `eval_<task>`,
    `eval_float64_<task>`), one per task and precision (GC-Man's `eval` repeats its first
    `eval_<task>`); a record without a dtype is float32 (what tune_gc evaluates in)."""
    out = {}
    for key, record in sorted(metadata.items()):
        if key.startswith("eval") and isinstance(record, dict) and "task" in record:
            out.setdefault((record["task"], record.get("dtype", "float32")), record)
    return out


def score_gains(gains: str, condition: Condition) -> dict:
    """Summary of GC set GAINS (a shipped NAME or a file) on CONDITION."""
    ctrl = build_controller(
        "gc", gains, condition.vehicle_params, device=condition.device, dtype=condition.torch_dtype
    )
    return evaluate(ctrl, condition).summary()


def score_policy(policy, condition: Condition) -> dict:
    """Summary of a policy (a quad_rl.policy.Policy, a shipped NAME or a file) on CONDITION
    (a Policy object's network is cast to the condition's dtype in place)."""
    ctrl = build_controller(
        "rl", policy, condition.vehicle_params, device=condition.device, dtype=condition.torch_dtype
    )
    return evaluate(ctrl, condition).summary()


def gc_on_episodes(gains: str, cfg: TrainConfig, episodes: int, purpose: str = "val") -> dict:
    """GC set GAINS on episodes 0..EPISODES-1 of CFG's task, dynamics and DR level (seed 0):
    the same episodes a training run of CFG validates on (purpose 'val')."""
    s = score_gains(gains, train_condition(cfg, episodes, purpose=purpose))
    return {
        "gains": gains,
        "purpose": purpose,
        "episodes": episodes,
        "reward_mean": s["reward_mean"],
        "reward_std": s["reward_std"],
    }


def policy_file_on_val(policy_path: Path, episodes: int) -> dict:
    """A policy file on EPISODES 'val' episodes of its own training config: mean, median,
    failures."""
    from quad_rl.policy import load_policy

    policy = load_policy(policy_path)
    cfg = config_from_dict(policy.metadata["config"])
    s = score_policy(policy, train_condition(cfg, episodes, purpose="val"))
    return {
        "episodes": episodes,
        "reward_mean": s["reward_mean"],
        "reward_median": s["reward_median"],
        "failures": s["failures"],
    }


def policy_held_out(policy, episodes: int = 1000, seed: int = 0, dtype: str = "float32") -> dict:
    """A policy's held-out summary: EPISODES 'eval' episodes (SEED) of its own training
    config, as train_rl's export records it."""
    cfg = config_from_dict(policy.metadata["config"])
    cond = train_condition(cfg, episodes, seed, purpose="eval").replace(dtype=dtype)
    return score_policy(policy, cond)
