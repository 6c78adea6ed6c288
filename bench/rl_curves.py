"""Validation curves of every shipped RL model against env-steps, next to its GC-Opt set.

    python bench/rl_curves.py [--runs-dir runs/rl] [--out bench/results]

For each shipped RL policy it reads the in-training validation that chose the exported
checkpoint ('val' episodes, seed 0, δ_p = 0.1): from its campaign folder
(campaign/<model>-s<seed>/val.jsonl: 1000 episodes every 5 M env-steps), else its run dir of
training/train_all_rl.sh (runs/rl/<model>-cpu-s0/val.jsonl: 200 episodes every training
minute), else from the policy file (metadata['val_curve']), else from bench/train_throughput.py's
checkpoints re-scored on 'val' (bench/results/reward_vs_wallclock*.json), else from the previous
rl_curves.json; a source counts only if it holds the shipped checkpoint. It draws the mean
reward against env-steps (the campaign's clock: a loaded machine slows a run but does not
move its curve), with the plateau rule's 100 M minimum and the run's last third marked.
The GC-Opt set of the same task, reference information, dynamics and DR level
(training.results_tables.gc_counterpart) is scored on the same episodes and drawn as a line.
It reports where each curve is: its best, its last, and the campaign rule's gain over the last
third, best(S) - best(2S/3) in env-steps S ("flat" when under the rule's 0.05). Writes
<out>/rl_curves.{json,png}; 'eval' episodes are never used here. Records the load average.
"""

import argparse
import json
import os
from pathlib import Path

import torch

from quad_sim.stats import percentiles
from training.campaign import CAMPAIGN_DIR, RULE
from training.plateau import best_up_to
from training.results_tables import file_name, gc_counterpart, load_all_policies
from training.runs import read_jsonl
from training.scoring import gc_on_episodes
from training.train_config import config_from_dict

REPO = Path(__file__).resolve().parents[1]
FLAT = RULE.gain
"""A curve of at least the rule's 100 M env-steps whose best 'val' reward gained less than this
over its last third (in env-steps) is flat: the campaign's plateau rule (training/plateau.py)."""


def summarize_curve(model: str, cfg, rows: list[dict], source: str) -> dict:
    """A curve from validation rows (val.jsonl's, or a policy file's metadata['val_curve']):
    its points, best, last and the change over its last third."""
    points = [
        {
            "train_time_min": r["train_time_s"] / 60,
            "env_steps": r["env_steps"],
            "reward_mean": r["val_reward_mean"],
            "failures": r["val_failures"],
        }
        for r in rows
    ]
    steps = points[-1]["env_steps"]
    gain = best_up_to(rows, steps) - best_up_to(rows, 2 * steps / 3)
    minutes = points[-1]["train_time_min"]
    return {
        "model": model,
        "source": source,
        "cfg": cfg,
        "episodes": rows[0]["val_episodes"],
        "points": points,
        "best": max(points, key=lambda p: p["reward_mean"]),
        "last": points[-1],
        "env_steps_per_s": steps / (minutes * 60) if minutes else None,
        "last_third_gain": gain,
        "flattened": gain < FLAT and steps >= RULE.min_env_steps,
    }


def rows_of_points(points: list[dict], episodes: int) -> list[dict]:
    """val.jsonl rows back from a curve's points (summarize_curve's inverse)."""
    return [
        {
            "train_time_s": p["train_time_min"] * 60,
            "env_steps": p["env_steps"],
            "val_reward_mean": p["reward_mean"],
            "val_failures": p["failures"],
            "val_episodes": episodes,
        }
        for p in points
    ]


def _holds_selection(points: list[dict], selection: dict, tolerance: float = 1e-9) -> bool:
    """Whether a curve passes through the checkpoint the policy file ships (same env-steps and
    'val' reward within TOLERANCE), i.e. is the curve of that training run and not of another."""
    if "env_steps" not in selection:  # selection 'last iteration': its last point
        return bool(points)
    return any(
        p["env_steps"] == selection["env_steps"]
        and abs(p["reward_mean"] - selection["val_reward_mean"]) < tolerance
        for p in points
    )


RESCORE_TOLERANCE = 1e-3
"""How close a re-scored checkpoint's 'val' reward must be to the one recorded at selection
(bench/train_throughput.py re-scores later, with code whose float rounding may differ)."""


def rescored_curve(model: str, cfg, run_name: str, selection: dict) -> dict | None:
    """The curve of bench/train_throughput.py's checkpoints re-scored on 'val'
    (bench/results/reward_vs_wallclock*.json) of the run named RUN_NAME, if it passes through
    the shipped checkpoint (same env-steps, 'val' reward within RESCORE_TOLERANCE); never for a
    policy shipped as its run's last iteration (no checkpoint to match)."""
    if "env_steps" not in selection:
        return None
    for path in sorted((REPO / "bench" / "results").glob("reward_vs_wallclock*.json")):
        data = json.loads(path.read_text())
        if data.get("purpose") != "val" or Path(data.get("run_dir", "")).name != run_name:
            continue
        rows = rows_of_points(data["points"], data["episodes"])
        source = f"{path.relative_to(REPO)} (checkpoints re-scored on 'val')"
        curve = summarize_curve(model, cfg, rows, source) if rows else None
        if curve and _holds_selection(curve["points"], selection, RESCORE_TOLERANCE):
            return curve
    return None


def shipped_curve(policy, runs_dir: Path, previous: dict) -> dict | None:
    """The 'val' curve of a shipped policy, from the first source that holds the checkpoint it
    ships: its campaign folder's or run dir's val.jsonl, the file's metadata['val_curve'], or
    the curve of the previous rl_curves.json (a checkout without the run dirs of earlier
    sessions)."""
    md = policy.metadata
    cfg = config_from_dict(md["config"])
    model, selection = md["name"], md.get("selection", {})
    run_dir = runs_dir / f"{model}-{cfg.schedule_name}-s{md['seed']}"
    campaign_dir = CAMPAIGN_DIR / f"{model}-s{md['seed']}"
    sources = [
        (f"{_shown(d)}/val.jsonl", read_jsonl(d / "val.jsonl")) for d in (campaign_dir, run_dir)
    ] + [("policy file metadata['val_curve']", md.get("val_curve") or [])]
    for source, rows in sources:
        curve = summarize_curve(model, cfg, rows, source) if rows else None
        if curve and _holds_selection(curve["points"], selection):
            return curve
    rescored = rescored_curve(model, cfg, run_dir.name, selection)
    if rescored:
        return rescored
    old = previous.get(curve_label(policy)) or previous.get(model)  # files before labels: model
    if old and _holds_selection(old["points"], selection):
        # the source stays the one the curve was first read from (older files: its run_dir)
        rows = rows_of_points(old["points"], old["episodes"])
        source = old.get("source") or f"{old['run_dir']}/val.jsonl"
        return {**summarize_curve(model, cfg, rows, source), "carried_over": True}
    return None


def _shown(path: Path) -> Path:
    return path.relative_to(REPO) if path.is_relative_to(REPO) else path


def curve_label(policy) -> str:
    """A shipped policy's curve name: its file's NAME and vehicle (a seed's copy differs from
    the model it was trained as, which names the shipped file too)."""
    vehicle = config_from_dict(policy.metadata["config"]).env.vehicle
    return f"{file_name(policy)} ({vehicle})"


def plot(curves: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(curves)
    cols = 3
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 3.4 * rows), squeeze=False)
    for ax, c in zip(axes.flat, curves, strict=False):
        x = [p["env_steps"] / 1e6 for p in c["points"]]
        y = [p["reward_mean"] for p in c["points"]]
        ax.axvspan(2 / 3 * x[-1], x[-1], color="0.9", label="last third")
        if x[-1] >= RULE.min_env_steps / 1e6:
            ax.axvline(RULE.min_env_steps / 1e6, color="0.5", ls=":", lw=1)
        ax.plot(x, y, "o-", ms=3, color="C0", label=f"RL, {c['episodes']} 'val' (δ_p = 0.1)")
        gc = c.get("gc")
        if gc:
            ax.axhline(
                gc["reward_mean"],
                color="C3",
                ls="--",
                label=f"{gc['gains']} ({gc['reward_mean']:.2f})",
            )
        ax.set_ylim(max(-20.0, min(y) - 1), 15)
        hours = c["last"]["train_time_min"] / 60
        ax.set_title(
            f"{c.get('label', c['model'])}\n{hours:.1f} h, best {c['best']['reward_mean']:.3f}, "
            f"gain over the last third {c['last_third_gain']:+.3f}",
            fontsize=9,
        )
        ax.set_xlabel("env-steps (M)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    axes[0][0].set_ylabel("mean reward (max 15)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def merge_copies(curves: list[dict]) -> list[dict]:
    """One curve per run: a seed's copy (RL-Opt-Liss-FF-s1) that is the shipped file of its
    model too (RL-Opt-Liss-FF) shares its source and points, so the two labels share a panel,
    'RL-Opt-Liss-FF = RL-Opt-Liss-FF-s1 (quadrotor)'; every label stays in 'labels'."""
    merged: dict[tuple, dict] = {}
    for c in curves:
        key = (c["source"], json.dumps(c["points"]))
        if key in merged:
            merged[key]["labels"].append(c["label"])
        else:
            merged[key] = {**c, "labels": [c["label"]]}
    for c in merged.values():
        names = sorted(label.rsplit(" (", 1)[0] for label in c["labels"])
        c["label"] = f"{' = '.join(names)} ({c['cfg'].env.vehicle})"
    return list(merged.values())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--runs-dir",
        type=Path,
        help="run dirs of training/train_all_rl.sh (default runs/rl, if present)",
    )
    ap.add_argument("--out", type=Path, default=REPO / "bench" / "results")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    if args.runs_dir is not None and not args.runs_dir.is_dir():
        ap.error(f"--runs-dir: '{args.runs_dir}' is not a directory")
    args.runs_dir = args.runs_dir or REPO / "runs" / "rl"
    torch.set_num_threads(args.threads)
    load_before = os.getloadavg()
    json_path = args.out / "rl_curves.json"
    previous = {  # by label: the seed copies share their model name with the shipped file
        label: c
        for c in (json.loads(json_path.read_text())["curves"] if json_path.is_file() else [])
        for label in c.get("labels") or [c.get("label", c["model"])]
    }
    curves = []
    for policy in load_all_policies():
        curve = shipped_curve(policy, args.runs_dir, previous)
        if curve is None:
            print(
                f"{policy.metadata['name']}: no 'val' curve holds its shipped checkpoint "
                f"(no run dir under {args.runs_dir}, no metadata['val_curve'], none in "
                f"{json_path}); skipped"
            )
        else:
            curves.append({**curve, "label": curve_label(policy)})
    if not curves:
        ap.error("no shipped RL policy has a 'val' curve (train with training/train_all_rl.sh)")
    curves = merge_copies(curves)
    scored = {}  # the seed copies share their GC set and episodes
    for c in curves:
        env = c["cfg"].env
        key = (gc_counterpart(c["model"]), env.vehicle, env.task, env.dynamics, env.dr_level)
        try:
            if (key, c["episodes"]) not in scored:
                scored[key, c["episodes"]] = gc_on_episodes(key[0], c["cfg"], c["episodes"])
            c["gc"] = scored[key, c["episodes"]]
        except FileNotFoundError as exc:
            print(f"{c['model']}: no GC counterpart ({exc})")
        gap = c["best"]["reward_mean"] - c["gc"]["reward_mean"] if c.get("gc") else None
        print(
            f"{c['label']:45s} best {c['best']['reward_mean']:7.3f} at "
            f"{c['best']['env_steps'] / 1e6:5.1f} M, last {c['last']['reward_mean']:7.3f} "
            f"at {c['last']['env_steps'] / 1e6:5.1f} M, gain over the last third "
            f"{c['last_third_gain']:+.3f} ({'flat' if c['flattened'] else 'rising'}), "
            f"{c['env_steps_per_s'] / 1e3:.1f} k steps/s"
            + (
                f", GC {c['gc']['reward_mean']:.3f} (best − GC {gap:+.3f})"
                if gap is not None
                else ""
            )
        )
    args.out.mkdir(parents=True, exist_ok=True)
    plot(curves, args.out / "rl_curves.png")
    rates = [c["env_steps_per_s"] for c in curves if c["env_steps_per_s"]]
    record = {
        "load_average_before": load_before,
        "load_average_after": os.getloadavg(),
        "env_steps_per_s": percentiles(rates, (0, 50, 100)),
        "curves": [{k: v for k, v in c.items() if k != "cfg"} for c in curves],
    }
    (args.out / "rl_curves.json").write_text(json.dumps(record, indent=1) + "\n")
    print(
        f"wrote {args.out / 'rl_curves.json'} and {args.out / 'rl_curves.png'} "
        f"(load {load_before[0]:.1f})"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
