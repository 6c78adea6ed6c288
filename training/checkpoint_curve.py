"""A training run's reward-vs-wall-clock curve: the validation reward (purpose 'val', δ_p = 0.1:
the stream that chooses checkpoints and recipes) of each of its checkpoints against training
time and env-steps, beside the training-episode reward of progress.jsonl and a GC set scored on
the same episodes; written as JSON and drawn as a PNG (bench/train_throughput.py's `curve`)."""

import json
import os
from pathlib import Path

from training.policy_export import evaluate, policy_from_checkpoint
from training.runs import checkpoints, read_jsonl
from training.scoring import gc_on_episodes


def reward_curve(
    run_dir: Path,
    episodes: int,
    out: Path,
    min_gap_min: float = 0.0,
    gc_gains: str | None = None,
    name: str = "reward_vs_wallclock",
) -> dict:
    """Validation reward of the run's checkpoints against training time and env-steps, next to
    the GC set's on the same episodes -> <out>/<name>.{json,png}."""
    load = os.getloadavg()[0]
    ckpts = checkpoints(run_dir)
    points = []
    last = -1e9
    for k, path in enumerate(ckpts):
        policy, infos = policy_from_checkpoint(path)
        minutes = infos["train_time"] / 60
        if minutes - last < min_gap_min and k != len(ckpts) - 1:
            continue
        last = minutes
        ev = evaluate(policy, infos["cfg"], episodes, purpose="val")
        points.append(
            {
                "checkpoint": path.name,
                "iteration": infos["iteration"],
                "train_time_min": infos["train_time"] / 60,
                "env_steps": infos["env"]["total_env_steps"],
                **{k: ev[k] for k in ("reward_mean", "reward_std", "pos_rmse_mean", "failures")},
            }
        )
        print(f"  {path.name}: {minutes:.1f} min -> {ev['reward_mean']:.3f}", flush=True)
    progress = read_jsonl(run_dir / "progress.jsonl")
    train = [
        {
            "train_time_min": r["train_time_s"] / 60,
            "env_steps": r["env_steps"],
            "train_episode_avg_reward": r["train_episode_avg_reward"],
            "delta_p": r["delta_p"],
        }
        for r in progress
    ]
    curve = {
        "run_dir": str(run_dir),
        "purpose": "val",
        "episodes": episodes,
        "points": points,
        "train": train,
        "loadavg": load,
    }
    if gc_gains:
        curve["gc"] = gc_on_episodes(gc_gains, infos["cfg"], episodes)
    (out / f"{name}.json").write_text(json.dumps(curve, indent=1))
    _plot(curve, out / f"{name}.png")
    return curve


def _plot(curve: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    tr, ev, gc = curve["train"], curve["points"], curve.get("gc")
    for ax, key, scale, label in (
        (axes[0], "train_time_min", 1.0, "training wall-clock (min)"),
        (axes[1], "env_steps", 1e-6, "environment steps (M)"),
    ):
        ax.plot(
            [r[key] * scale for r in tr],
            [r["train_episode_avg_reward"] for r in tr],
            color="0.6",
            lw=1,
            label="training episodes (current δ_p)",
        )
        ax.plot(
            [p[key] * scale for p in ev],
            [p["reward_mean"] for p in ev],
            "o-",
            color="C0",
            ms=3,
            label=f"'{curve['purpose']}' episodes ({curve['episodes']}, δ_p = 0.1)",
        )
        if gc is not None:
            ax.axhline(
                gc["reward_mean"],
                color="C3",
                ls="--",
                label=f"{gc['gains']} on the same episodes ({gc['reward_mean']:.2f})",
            )
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("average reward (max 15)")
    bottom = min(p["reward_mean"] for p in ev) if ev else 0.0
    axes[0].set_ylim(max(-20.0, bottom - 1), 15)
    axes[1].legend(loc="lower right", fontsize=8)
    fig.suptitle(f"{Path(curve['run_dir']).name} (2-core CPU, load {curve['loadavg']:.1f})")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
