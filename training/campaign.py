"""The RL campaign: every RL model of the experiments trained until the plateau rule holds.

    nice -n 19 python -m training.campaign            # train / resume every unfinished run
    nice -n 19 python -m training.campaign --only RL-Opt-Liss-FF_aerial_manipulator-s0
    python -m training.campaign --status              # one line per run (writes no file)

Each run lives in campaign/<model>-s<seed>/, a committed folder: its newest checkpoint
(everything needed to continue exactly: training/train_rl.py's checkpoint), best_val.pt,
progress.jsonl, val.jsonl and, once finished, policy.pt and result.json. Runs outlive sessions:
the command above continues every unfinished run from what is committed, one after another;
with --commit-every-min (default 25) it commits each run's folder at its first checkpoint past
that interval and when the run finishes, so a session that ends loses at most that much.

The recipe is the `cpu` schedule of training/rl_configs.py, unchanged, with a wall-clock-free
schedule: validation on 1000 'val' episodes every 5 M env-steps, the plateau rule of
training/plateau.py (>= 100 M env-steps, stop when the best 'val' reward gained < 0.05 over the
last third, cap 200 M). A finished run is exported with its held-out metrics on 1000 'eval'
episodes (reported only; float32 as train_rl records them, and float64, the precision a later
re-evaluation reproduces exactly) and its failures on 5000 'val' episodes; a run marked `ship`
replaces the shipped policy file when its best 'val' reward beats the shipped file's on the same
1000 'val' episodes (chosen on 'val', never on 'eval'); a run with `keep_as` is also shipped under
that name (the headline's three seeds, RL-Opt-Liss-FF-s<seed>: the `seeds` experiment).

The PPO update runs torch.compile'd (--torch-compile, default 'default'): the same maths as
eager to rounding (tests/training/test_torch_compile.py), ~10 % more env-steps/s on the 2-core
CPU (bench/results/ppo_update_profile.json); runs begun eager resume compiled.
"""

import argparse
import dataclasses
import json
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import torch

from quad_eval.run_metadata import commit_label
from quad_rl.policy import load_policy, save_policy
from quad_sim.atomic_file import atomic_write_text
from training.plateau import PlateauRule, judge
from training.policy_export import evaluate
from training.rl_configs import get_config
from training.runs import read_jsonl, resume_latest
from training.scoring import policy_held_out
from training.train_config import COMPILE_MODES, TrainConfig, apply_overrides
from training.trainer import Trainer

REPO = Path(__file__).resolve().parents[1]
CAMPAIGN_DIR = REPO / "campaign"
POLICIES = REPO / "ros2_ws" / "src" / "quad_rl" / "config" / "policies"

RULE = PlateauRule(min_env_steps=100_000_000, max_env_steps=200_000_000, gain=0.05)
VAL_EPISODES = 1000
VAL_EVERY_STEPS = 5_000_000
FAILURE_EPISODES = 5000
"""'val' episodes a finished run's failures are counted on (1000 cannot see a 0.2 % rate)."""
EVAL_EPISODES = 1000
CHECKPOINT_EVERY_S = 120.0


@dataclass(frozen=True)
class Run:
    model: str
    seed: int = 0
    ship: bool = True
    """Replace the shipped policy file of MODEL when better on 'val'."""
    keep_as: str | None = None
    """Also ship the finished policy as this NAME, whatever 'val' says (the seed experiment's
    models: RL-Opt-Liss-FF-s<seed>)."""

    @property
    def name(self) -> str:
        return f"{self.model}-s{self.seed}"

    @property
    def run_dir(self) -> Path:
        return CAMPAIGN_DIR / self.name

    @property
    def shipped_path(self) -> Path:
        name, vehicle = self.model.split("_", 1)
        return POLICIES / vehicle / f"{name}.pt"

    @property
    def kept_path(self) -> Path | None:
        """Where KEEP_AS ships (next to the shipped models), None without one."""
        return self.shipped_path.with_name(f"{self.keep_as}.pt") if self.keep_as else None


RUNS = (
    Run("RL-Opt-Liss-FF_aerial_manipulator"),
    Run("RL-Opt-Hover-FF_aerial_manipulator"),
    Run("RL-Opt-Liss-None_aerial_manipulator"),
    Run("RL-Opt-Hover-None-EE_aerial_manipulator"),
    Run("RL-Opt-Hover-None-COM_aerial_manipulator"),
    Run("RL-Opt-Liss-FF-DR20_quadrotor"),
    Run("RL-Opt-Liss-FF-DR40_quadrotor"),
    Run("RL-Opt-Liss-FF-Realistic_quadrotor"),
    # the headline model: the shipped seed (1) under the rule, then two more seeds; each also
    # kept as RL-Opt-Liss-FF-s<seed> for the seed experiment (RL - GC per seed)
    Run("RL-Opt-Liss-FF_quadrotor", seed=1, keep_as="RL-Opt-Liss-FF-s1"),
    Run("RL-Opt-Liss-FF_quadrotor", seed=0, ship=False, keep_as="RL-Opt-Liss-FF-s0"),
    Run("RL-Opt-Liss-FF_quadrotor", seed=2, ship=False, keep_as="RL-Opt-Liss-FF-s2"),
)
"""In training order: the eight models of the experiments, then the headline model's seeds."""


def campaign_config(model: str, torch_compile: str = "default") -> TrainConfig:
    """The cpu recipe of MODEL on the campaign's env-step schedule (no wall-clock budget), its
    PPO update compiled with mode TORCH_COMPILE ('none': eager)."""
    cfg = get_config(model, "cpu")
    cfg = apply_overrides(
        cfg,
        ppo={"torch_compile": torch_compile},
        schedule={
            "max_iterations": 10**9,
            "val_episodes": VAL_EPISODES,
            "val_every_steps": VAL_EVERY_STEPS,
            "save_every": 10**9,
            "save_every_s": CHECKPOINT_EVERY_S,
            "keep_checkpoints": 1,
            "max_env_steps": RULE.max_env_steps,
            "plateau_gain": RULE.gain,
            "plateau_min_env_steps": RULE.min_env_steps,
        },
    )
    return dataclasses.replace(
        cfg, schedule=dataclasses.replace(cfg.schedule, time_budget_s=None, val_every_s=None)
    )


class Committer:
    """Commits a run's folder (and the files it ships) at most every EVERY_S seconds; a failed
    commit (e.g. another git command holding the index) is retried at the next checkpoint."""

    def __init__(self, every_s: float | None, repo: Path = REPO):
        self.every_s, self.repo = every_s, Path(repo)
        self.last = time.monotonic()

    def maybe(self, paths: list[Path], message: str, force: bool = False) -> bool:
        if self.every_s is None or not (force or time.monotonic() - self.last >= self.every_s):
            return False
        rel = [str(Path(p).resolve().relative_to(self.repo.resolve())) for p in paths]
        for cmd in (
            ["git", "add", "-A", "--", *rel],
            ["git", "commit", "-q", "-m", message, "--", *rel],
        ):
            done = subprocess.run(cmd, cwd=self.repo, capture_output=True, text=True)
            if done.returncode != 0 and "nothing to commit" not in done.stdout + done.stderr:
                print(
                    f"campaign: '{' '.join(cmd[:2])}' failed, retried at the next checkpoint: "
                    f"{(done.stderr or done.stdout).strip().splitlines()[:1]}",
                    flush=True,
                )
                return False
        self.last = time.monotonic()
        return True


def status_line(run: Run) -> str:
    result = run.run_dir / "result.json"
    if result.is_file():
        data = json.loads(result.read_text())
        return (
            f"{run.name:50s} done     {data['verdict']['summary']}; "
            f"{data['val_failures']['failures']} failures of {FAILURE_EPISODES} 'val'"
        )
    rows = read_jsonl(run.run_dir / "val.jsonl")
    if not rows:
        return f"{run.name:50s} pending"
    return f"{run.name:50s} running  {judge(rows, RULE).describe()}"


def finish(run: Run, trainer: Trainer, command: str) -> dict:
    """Export a finished run, count its failures on 5000 'val' episodes, ship it when better on
    'val' than the shipped file, and write result.json."""
    cfg = trainer.cfg
    policy = trainer.export(run.run_dir / "policy.pt", EVAL_EPISODES, command)
    failures = evaluate(policy, cfg, FAILURE_EPISODES, purpose="val")
    result = {
        "model": run.model,
        "seed": run.seed,
        "rule": {**dataclasses.asdict(RULE), "text": RULE.describe()},
        "verdict": trainer.verdict.to_dict(),
        "env_steps": trainer.env.total_env_steps,
        "train_time_s": round(trainer.train_time, 1),
        "val_time_s": round(sum(r.get("val_s", 0.0) for r in read_jsonl(trainer.val_path)), 1),
        "best_val": trainer.best_val,
        "val_failures": {k: failures[k] for k in ("episodes", "failures", "reward_mean")},
        "eval": policy.metadata.get("eval"),
        "commands": trainer.commands,
        "commits": trainer.commits,
        "shipped": False,
    }
    # the held-out record a later re-evaluation reproduces exactly (bench/shipped_models.py);
    # measured on a fresh copy, as the evaluation casts the network to float64
    result["eval_float64"] = policy_held_out(
        load_policy(run.run_dir / "policy.pt"), EVAL_EPISODES, dtype="float64"
    )
    policy.metadata["eval_float64"] = result["eval_float64"]
    policy.metadata["val_failures"] = result["val_failures"]
    policy.metadata["plateau"] = result["verdict"]
    save_policy(run.run_dir / "policy.pt", policy.network, policy.metadata)
    if run.ship:
        best = trainer.best_val["val_reward_mean"]
        old = (
            evaluate(load_policy(run.shipped_path), cfg, VAL_EPISODES, purpose="val")
            if run.shipped_path.is_file()
            else None
        )
        result["shipped_before_val"] = old["reward_mean"] if old else None
        if old is None or best > old["reward_mean"]:
            save_policy(run.shipped_path, policy.network, policy.metadata)
            result["shipped"] = True
    if run.kept_path is not None:
        save_policy(run.kept_path, policy.network, policy.metadata)
        result["kept_as"] = run.keep_as
    atomic_write_text(run.run_dir / "result.json", json.dumps(result, indent=1) + "\n")
    from training import results_tables  # the table shows finished runs: keep it current

    atomic_write_text(results_tables.RL_TABLE, results_tables.render_rl_table())
    return result


def restore_kept(run: Run) -> Path | None:
    """Ship a finished run's policy.pt again as KEEP_AS when that file is missing (deleted, or
    a run finished before it had keep_as); the path written, else None."""
    source = run.run_dir / "policy.pt"
    if run.kept_path is None or run.kept_path.is_file() or not source.is_file():
        return None
    policy = load_policy(source)
    save_policy(run.kept_path, policy.network, policy.metadata)
    return run.kept_path


def train_run(
    run: Run, committer: Committer, commit: str, command: str, cfg: TrainConfig | None = None
) -> dict:
    """Train (or resume) RUN until the rule stops it, then finish it; CFG defaults to
    campaign_config(run.model)."""
    cfg = cfg or campaign_config(run.model)

    def on_checkpoint(path: Path) -> None:
        rows = read_jsonl(run.run_dir / "val.jsonl")
        committer.maybe(
            [run.run_dir],
            f"campaign: {run.name} checkpoint {path.name}, {judge(rows, RULE).describe()}",
        )

    trainer = Trainer(
        cfg, run.run_dir, seed=run.seed, tensorboard=False, on_checkpoint=on_checkpoint
    )
    latest = resume_latest(trainer)
    if latest is not None:
        print(
            f"=== {run.name}: resumed {latest.name} at {trainer.env.total_env_steps / 1e6:.1f} M "
            f"env-steps",
            flush=True,
        )
    else:
        print(f"=== {run.name}: new run in {run.run_dir}", flush=True)
    trainer.commands.append(command)
    trainer.commits.append(commit)
    if not (trainer.verdict and trainer.verdict.done):
        trainer.train(cfg.schedule.max_iterations)
    result = finish(run, trainer, command)
    from training.results_tables import RL_TABLE

    paths = [run.run_dir, RL_TABLE] + ([run.shipped_path] if result["shipped"] else [])
    paths += [run.kept_path] if run.kept_path is not None else []
    committer.maybe(
        paths,
        f"campaign: {run.name} finished, {result['verdict']['summary']}; "
        f"{result['val_failures']['failures']} failures of {FAILURE_EPISODES} 'val'"
        + ("; shipped" if result["shipped"] else ""),
        force=True,
    )
    print(f"=== {run.name}: {result['verdict']['summary']}", flush=True)
    return result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--only",
        nargs="+",
        metavar="RUN",
        help=f"run names to train (default: all, in order): {', '.join(r.name for r in RUNS)}",
    )
    ap.add_argument("--status", action="store_true", help="print each run's state and exit")
    ap.add_argument("--threads", type=int, default=2, help="torch intra-op threads")
    ap.add_argument(
        "--torch-compile",
        choices=COMPILE_MODES,
        default="default",
        help="torch.compile mode of the PPO networks ('none': eager; compiling needs a C++ "
        "compiler); the same maths either way, a resume may change it (default: %(default)s)",
    )
    ap.add_argument(
        "--commit-every-min",
        type=float,
        default=25.0,
        help="commit a run's folder this often (0: never commit)",
    )
    args = ap.parse_args(argv)
    names = {r.name: r for r in RUNS}
    unknown = sorted(set(args.only or []) - set(names))
    if unknown:
        ap.error(f"--only: unknown run(s) {unknown}; runs are {sorted(names)}")
    if args.threads < 1 or args.commit_every_min < 0:
        ap.error("--threads must be >= 1 and --commit-every-min >= 0")
    runs = [names[n] for n in args.only] if args.only else list(RUNS)
    if args.status:
        for run in runs:
            print(status_line(run))
        return 0
    torch.set_num_threads(args.threads)
    commit = commit_label()
    command = "python -m training.campaign " + " ".join(
        shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv)
    )
    committer = Committer(args.commit_every_min * 60 if args.commit_every_min > 0 else None)
    for run in runs:
        if (run.run_dir / "result.json").is_file():
            restored = restore_kept(run)
            print(
                f"=== {run.name}: finished, skipped"
                + (f"; restored {restored} from its policy.pt" if restored else ""),
                flush=True,
            )
            continue
        train_run(run, committer, commit, command, campaign_config(run.model, args.torch_compile))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
