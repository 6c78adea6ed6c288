#!/usr/bin/env python3
"""Is the Simple-tuned GC's collapse under motor lag a property of the tuning, or of one study?

Tunes GC-Opt-Liss-FF (quadrotor, Simple dynamics, mode ff) with 3 tuning seeds (0, 1, 2) at the
full budget (250 trials x 256 'tune' episodes) through training/tune_gc.py, each into its own
resumable SQLite study under runs/lag_robustness/. Each seed's 5 best COMPLETE trials (by the
tuning objective) are evaluated on 1000 'eval' episodes (seed 0) under Simple dynamics and under
Realistic dynamics with SPEC's motor time constant tau_m = 0.017 s. A trial survives when at most
1 % of its Realistic episodes diverge (quad_eval.experiments.lag.BREAK_RATE).

    flock .git/heavy.lock python bench/lag_robustness.py

Prints a table and writes bench/results/lag_robustness.{json,md,png}.
"""

import argparse
import dataclasses
import json
import math
import os
import shlex
import sys
import time
from pathlib import Path

import optuna
import torch

from quad_eval.evaluation import Condition, evaluate
from quad_eval.experiments.lag import BREAK_RATE
from quad_eval.run_metadata import run_metadata
from quad_gc.controller import GeometricController
from quad_gc.gains import GainSet
from quad_sim.vehicles import QUADROTOR
from training.tune_gc import TuneConfig, gain_names, open_study, tune

ROOT = Path(__file__).resolve().parents[1]
STUDY_DIR = Path("runs/lag_robustness")
"""Where the studies live (relative to the repository root)."""
SEEDS = (0, 1, 2)
TOP_K = 5
EVAL_EPISODES = 1000
DAMPING_FORMULA = "zeta_xy = kw_xy / (2 sqrt(kR_xy))"
"""Damping ratio of the x/y attitude error dynamics dw = -kR e_R - kw e_w (unit inertia: the
gains are angular accelerations), linearised: e'' + kw e' + kR e = 0, omega_n = sqrt(kR)."""


def damping_ratio(kR: float, kw: float) -> float:
    """zeta = kw / (2 sqrt(kR)) (kR in rad/s^2 per rad, kw in 1/s); inf when kR <= 0."""
    return kw / (2.0 * math.sqrt(kR)) if kR > 0 else math.inf


def survives(failures: int, episodes: int, rate: float = BREAK_RATE) -> bool:
    """At most `rate` of the episodes diverge."""
    return failures <= rate * episodes


def top_trials(study: optuna.Study, k: int = TOP_K) -> list[optuna.trial.FrozenTrial]:
    """The k best COMPLETE trials by objective (ties: lower trial number first)."""
    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    return sorted(done, key=lambda t: (-t.value, t.number))[:k]


def tune_config(seed: int, trials: int, episodes: int, study_dir: Path = STUDY_DIR) -> TuneConfig:
    """GC-Opt-Liss-FF quadrotor Simple tuning, its study in <study_dir>/<study>.db."""
    cfg = TuneConfig(
        task="lissajous",
        vehicle="quadrotor",
        dynamics="simple",
        mode="ff",
        trials=trials,
        episodes=episodes,
        seed=seed,
        threads=1,
    )
    return dataclasses.replace(cfg, storage=f"sqlite:///{study_dir / cfg.study_name()}.db")


def score(gains: GainSet, model: str, episodes: int) -> dict:
    """Summary (reward r/dt, failures, ...) on `episodes` 'eval' Lissajous episodes, seed 0."""
    cond = Condition(QUADROTOR, "lissajous", model, purpose="eval", episodes=episodes)
    return evaluate(GeometricController(gains, QUADROTOR), cond).summary()


def summary_sentences(rows: list[dict]) -> list[str]:
    """How many survive, their gains, and the Simple reward the best survivor gives up."""
    alive = [r for r in rows if r["survives"]]
    out = [
        f"{len(alive)} of {len(rows)} trials survive τ_m = "
        f"{1000 * QUADROTOR.motor_time_constant:g} ms (at most {100 * BREAK_RATE:g} % of "
        f"{rows[0]['episodes']} Realistic 'eval' episodes diverge)."
    ]
    zetas, krs, kws = ([r[k] for r in rows] for k in ("zeta_xy", "kR_xy", "kw_xy"))
    out.append(
        f"Over the {len(rows)}: ζ_xy {min(zetas):.2f}-{max(zetas):.2f} "
        f"({DAMPING_FORMULA}), kR_xy {min(krs):.0f}-{max(krs):.0f}, "
        f"kw_xy {min(kws):.1f}-{max(kws):.1f}."
    )
    best = max(rows, key=lambda r: r["simple_reward"])
    if not alive:
        out.append("No set among them tolerates the lag.")
        return out
    for r in alive:
        out.append(
            f"Survivor seed {r['seed']} trial {r['trial']}: kR_xy {r['kR_xy']:.1f}, "
            f"kw_xy {r['kw_xy']:.2f}, ζ_xy {r['zeta_xy']:.2f}; Simple "
            f"{r['simple_reward']:.3f}, Realistic {r['realistic_reward']:.3f} "
            f"({r['realistic_failures']} failures)."
        )
    top = max(alive, key=lambda r: r["simple_reward"])
    gap = best["simple_reward"] - top["simple_reward"]
    out.append(
        f"The best survivor (seed {top['seed']} trial {top['trial']}, Simple "
        f"{top['simple_reward']:.3f}) gives up {gap:.3f} of Simple reward against the "
        f"best trial overall (seed {best['seed']} trial {best['trial']}, "
        f"{best['simple_reward']:.3f}), on the same {best['episodes']} 'eval' episodes."
    )
    return out


def markdown(rows: list[dict], sentences: list[str]) -> str:
    head = (
        "| seed | trial | objective (tune) | kR_xy | kw_xy | ζ_xy | Simple reward | "
        "Simple failures | Realistic reward | Realistic failures | survives |"
    )
    lines = [head, "|" + "---|" * 11]
    for r in rows:
        lines.append(
            f"| {r['seed']} | {r['trial']} | {r['objective']:.4f} | {r['kR_xy']:.1f} | "
            f"{r['kw_xy']:.2f} | {r['zeta_xy']:.3f} | {r['simple_reward']:.3f} | "
            f"{r['simple_failures']} | {r['realistic_reward']:.3f} | "
            f"{r['realistic_failures']} | {'yes' if r['survives'] else 'no'} |"
        )
    return "\n".join(lines) + "\n\n" + "\n".join(f"- {s}" for s in sentences) + "\n"


def scatter(rows: list[dict], path: Path) -> None:
    """kR_xy vs kw_xy, marker = survives or not, with lines of constant damping ratio."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    kr = torch.linspace(1, 1000, 200)
    for z in (0.25, 0.5, 1.0, 2.0):
        ax.plot(kr, 2 * z * kr.sqrt(), color="0.8", lw=0.8, zorder=0)
        ax.annotate(f"ζ={z:g}", (1000, 2 * z * math.sqrt(1000)), fontsize=7, color="0.5")
    for ok, marker, label in ((True, "o", "survives"), (False, "x", "diverges")):
        sel = [r for r in rows if r["survives"] == ok]
        for seed, color in zip(SEEDS, ("C0", "C1", "C2"), strict=True):
            pts = [r for r in sel if r["seed"] == seed]
            if pts:
                ax.scatter(
                    [r["kR_xy"] for r in pts],
                    [r["kw_xy"] for r in pts],
                    marker=marker,
                    color=color,
                    label=f"seed {seed}, {label}",
                )
    ax.set_xlim(0, 1100)
    ax.set_xlabel("kR_xy (rad/s² per rad)")
    ax.set_ylabel("kw_xy (1/s)")
    ax.set_title(
        f"GC-Opt-Liss-FF top-{TOP_K} trials per seed under τ_m = "
        f"{1000 * QUADROTOR.motor_time_constant:g} ms",
        fontsize=9,
    )
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--trials", type=int, default=250)
    p.add_argument("--episodes", type=int, default=256, help="tuning episodes per trial")
    p.add_argument("--eval-episodes", type=int, default=EVAL_EPISODES)
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results")
    p.add_argument("--study-dir", type=Path, default=STUDY_DIR)
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    os.chdir(ROOT)
    args.study_dir.mkdir(parents=True, exist_ok=True)
    command = "python bench/lag_robustness.py " + shlex.join(sys.argv[1:] if argv is None else argv)
    load_before, start = os.getloadavg(), time.monotonic()
    rows, studies = [], {}
    for seed in SEEDS:
        cfg = tune_config(seed, args.trials, args.episodes, args.study_dir)
        t0 = time.monotonic()
        log = open_study(cfg)
        log.set_user_attr("commands", list(log.user_attrs.get("commands", [])) + [command])
        study = tune(cfg, progress=True)
        study.set_user_attr(
            "tuning_wall_time_s",
            float(study.user_attrs.get("tuning_wall_time_s", 0.0)) + time.monotonic() - t0,
        )
        studies[seed] = {
            "study": cfg.study_name(),
            "storage": cfg.storage_url(),
            "trials_completed": len(
                study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
            ),
            "tuning_wall_time_s": round(study.user_attrs["tuning_wall_time_s"], 1),
            "best_trial": study.best_trial.number,
            "best_value": study.best_value,
        }
        for t in top_trials(study):
            values = {k: float(t.params[k]) for k in gain_names(cfg.mode)}
            gains = GainSet(
                **values, mode=cfg.mode, vehicle="quadrotor", name=f"{cfg.study_name()}-t{t.number}"
            )
            simple = score(gains, "simple", args.eval_episodes)
            real = score(gains, "realistic", args.eval_episodes)
            row = {
                "seed": seed,
                "trial": t.number,
                "objective": float(t.value),
                **values,
                "zeta_xy": damping_ratio(values["kR_xy"], values["kw_xy"]),
                "zeta_z": damping_ratio(values["kR_z"], values["kw_z"]),
                "episodes": args.eval_episodes,
                "simple_reward": simple["reward_mean"],
                "simple_failures": simple["failures"],
                "realistic_reward": real["reward_mean"],
                "realistic_failures": real["failures"],
                "survives": survives(real["failures"], args.eval_episodes),
                "simple": simple,
                "realistic": real,
            }
            rows.append(row)
            print(
                f"seed {seed} trial {t.number:3d} obj {t.value:.4f}  kR_xy {values['kR_xy']:6.1f}"
                f"  kw_xy {values['kw_xy']:6.2f}  zeta {row['zeta_xy']:.3f}  simple "
                f"{simple['reward_mean']:7.3f} ({simple['failures']})  realistic "
                f"{real['reward_mean']:7.3f} ({real['failures']})  "
                f"{'survives' if row['survives'] else 'diverges'}",
                flush=True,
            )
    sentences = summary_sentences(rows)
    table = markdown(rows, sentences)
    print("\n" + table)
    wall = time.monotonic() - start
    result = run_metadata(
        benchmark="lag_robustness",
        command_run=command,
        wall_time_s=round(wall, 1),
        loadavg_before=load_before,
        loadavg_after=os.getloadavg(),
        torch_threads=1,
        tuning={
            "task": "lissajous",
            "vehicle": "quadrotor",
            "dynamics": "simple",
            "mode": "ff",
            "trials": args.trials,
            "episodes": args.episodes,
            "seeds": list(SEEDS),
            "top_k": TOP_K,
            "studies": studies,
        },
        evaluation={
            "episodes": args.eval_episodes,
            "purpose": "eval",
            "seed": 0,
            "task": "lissajous",
            "dynamics": ["simple", "realistic"],
            "tau_m_s": QUADROTOR.motor_time_constant,
            "delta_p": 0.1,
        },
        survival_rule=f"failures <= {BREAK_RATE:g} x episodes under Realistic dynamics",
        damping_formula=DAMPING_FORMULA,
        rows=rows,
        summary=sentences,
    )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "lag_robustness.json").write_text(json.dumps(result, indent=1) + "\n")
    header = (
        f"# GC-Opt-Liss-FF lag robustness over tuning seeds\n\n`{command}` at commit "
        f"{result['commit']}{' (dirty)' if result['dirty'] else ''}, wall time "
        f"{wall / 60:.1f} min.\n\n"
    )
    (args.out / "lag_robustness.md").write_text(header + table)
    scatter(rows, args.out / "lag_robustness.png")
    print(f"wrote {args.out}/lag_robustness.{{json,md,png}} ({wall / 60:.1f} min)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
