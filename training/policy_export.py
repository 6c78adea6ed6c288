"""The one builder of policy files (quad_rl.policy): the metadata every policy of a TrainConfig
carries, the deterministic actor of a live algorithm or of a checkpoint, the held-out
evaluation, and the exported file with its provenance and its choice on 'val'."""

from pathlib import Path

from quad_eval.evaluation import Condition
from quad_eval.evaluation import evaluate as evaluate_condition
from quad_eval.metrics import summarize
from quad_eval.objective import ObjectiveConfig
from quad_eval.run_metadata import commit_label
from quad_rl.action import ActionScaling
from quad_rl.controller import PolicyController
from quad_rl.policy import Policy, actor_state_to_network, load_policy, save_policy
from quad_sim.vehicles import load_vehicle, vehicle_to_dict
from training.runs import load_checkpoint_blob, read_jsonl
from training.train_config import TrainConfig, config_from_dict

VAL_CURVE_KEYS = (
    "iteration",
    "env_steps",
    "train_time_s",
    "delta_p",
    "action_std",
    "val_episodes",
    "val_reward_mean",
    "val_failures",
)
"""The columns of val.jsonl a policy file keeps as metadata['val_curve'] (its training curve on
the 'val' episodes, so bench/rl_curves.py can redraw it from the shipped file alone)."""
DELTA_P = 0.1
"""The position tolerance (m) of every validation and evaluation (SPEC.md)."""


def policy_metadata(cfg: TrainConfig, **extra) -> dict:
    """The metadata every policy file of CFG carries (observation layout, action scaling,
    vehicle, task, dynamics, DR level, training config), plus EXTRA."""
    vehicle = load_vehicle(cfg.env.vehicle)
    return {
        "name": cfg.name,
        "observation": cfg.env.layout.to_dict(),
        "action": ActionScaling.for_vehicle(vehicle).to_dict(),
        "vehicle": vehicle_to_dict(vehicle),
        "task": cfg.env.task,
        "dynamics": cfg.env.dynamics,
        "dr_level": cfg.env.dr_level,
        "config": cfg.to_dict(),
        **extra,
    }


def current_policy(alg, cfg: TrainConfig, env, **extra) -> Policy:
    """The deterministic actor of rsl_rl algorithm ALG as a Policy (on the cpu)."""
    net = actor_state_to_network(
        alg.get_policy().state_dict(), env.obs_size, cfg.ppo.hidden_dims, cfg.ppo.activation
    )
    return Policy(net.cpu(), policy_metadata(cfg, **extra))


def policy_from_checkpoint(path: str | Path) -> tuple[Policy, dict]:
    """The deterministic actor of a training checkpoint, and the checkpoint's infos
    (train_time, env counters, config)."""
    blob = load_checkpoint_blob(path)
    infos = blob["infos"]
    cfg = config_from_dict(infos["config"])
    net = actor_state_to_network(
        blob["actor_state_dict"], cfg.env.layout.size, cfg.ppo.hidden_dims, cfg.ppo.activation
    )
    meta = policy_metadata(cfg, checkpoint=str(path), iteration=int(blob["iter"]))
    return Policy(net, meta, Path(path)), {**infos, "cfg": cfg, "iteration": int(blob["iter"])}


def condition(
    cfg: TrainConfig, episodes: int, seed: int = 0, device="cpu", purpose: str = "eval"
) -> Condition:
    """Episodes 0..episodes-1 of (CFG's task, seed, purpose) under CFG's vehicle, dynamics and
    DR level, scored at δ_p = 0.1 with CFG's reward kernel."""
    return Condition(
        vehicle=cfg.env.vehicle,
        task=cfg.env.task,
        dynamics=cfg.env.dynamics,
        dr_level=cfg.env.dr_level,
        purpose=purpose,
        seed=seed,
        episodes=episodes,
        objective=ObjectiveConfig(delta_p=DELTA_P, kernel=cfg.env.kernel),
        device=device,
    )


def evaluate(
    policy: Policy,
    cfg: TrainConfig,
    episodes: int,
    seed: int = 0,
    device="cpu",
    purpose: str = "eval",
) -> dict:
    """Held-out metrics (δ_p = 0.1) on episodes 0..episodes-1 of (task, seed, purpose): 'val'
    to choose anything (a checkpoint, a recipe), 'eval' only to report."""
    cond = condition(cfg, episodes, seed, device, purpose)
    controller = PolicyController(policy, cond.vehicle_params, device=device)
    out = summarize(evaluate_condition(controller, cond).metrics)
    out.update(
        {
            "task": cfg.env.task,
            "seed": seed,
            "purpose": purpose,
            "delta_p": DELTA_P,
            "dynamics": cfg.env.dynamics,
            "dr_level": cfg.env.dr_level,
        }
    )
    return out


def export_policy(
    trainer, path: Path, eval_episodes: int, command: str, select: str = "best_val"
) -> Policy:
    """Write TRAINER's policy file: the best checkpoint on the validation episodes (select
    'best_val', when validation ran) or the last one ('last'), with its provenance and its
    metrics on `eval_episodes` held-out 'eval' episodes (reported, never used to choose).
    Its commit is the one the latest command line trained at, not the tree at export."""
    if select not in ("best_val", "last"):
        raise ValueError(f"export select must be 'best_val' or 'last', got '{select}'")
    commit = trainer.commits[-1] if trainer.commits else commit_label()
    meta = {
        "command": command,
        "command_history": list(trainer.commands) or [command],
        "commit": commit,
        "commit_history": list(trainer.commits) or [commit],
        "seed": trainer.seed,
        "training": trainer.training_record(),
    }
    policy = current_policy(trainer.alg, trainer.cfg, trainer.env, **meta)
    if select == "best_val" and trainer.best_val is not None:
        best = load_policy(trainer.run_dir / "best_val.pt")
        policy = Policy(best.network, {**best.metadata, **meta})
        policy.metadata["selection"] = {
            "rule": "best 'val' reward of the validations",
            **trainer.best_val,
        }
    else:
        policy.metadata["selection"] = {"rule": "last iteration"}
    if rows := read_jsonl(trainer.val_path):
        policy.metadata["val_curve"] = [{k: row[k] for k in VAL_CURVE_KEYS} for row in rows]
    if eval_episodes > 0:
        policy.metadata["eval"] = evaluate(policy, trainer.cfg, eval_episodes)
    save_policy(path, policy.network, policy.metadata)
    return policy
