"""The command line of a tuner (training/tune_gc.py, training/tune.py), generated from its
config dataclass (a training.tuning.TuningConfig) and RunOptions by training/config_cli.py, and
the run every tuner makes: record the invocation, tune, choose on 'val', measure held-out."""

import argparse
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from quad_sim.vehicles import load_vehicle
from training import trial_selection, tuning
from training.config_cli import add_config_options, config_options, config_overrides
from training.optuna_storage import check_storage_url, fail_stale_trials


@dataclass(frozen=True)
class RunOptions:
    """How one invocation runs and what it writes (not part of the study's identity)."""

    workers: int = 1
    """Processes sharing the study."""
    val_top_k: int = trial_selection.VAL_TOP_K
    """Best trials (on the tuning episodes) re-scored on 'val' to choose one."""
    val_episodes: int = trial_selection.VAL_EPISODES
    """Validation episodes that choose among them."""
    eval_episodes: int = trial_selection.EVAL_EPISODES
    """Held-out 'eval' episodes (seed 0) reported in the file (0: none)."""
    name: str | None = None
    """Name of the tuned set (none: from the options)."""
    out: str | None = None
    """The file written (none: runs/tuning/<name>.yaml)."""
    no_progress: bool = field(default=False, metadata={"flag": True})
    """No progress bar."""
    fail_stale: bool = field(default=False, metadata={"flag": True})
    """Before starting, mark RUNNING trials left by a killed run as FAIL (only when no other
    worker is using the study)."""

    def check(self) -> None:
        if self.workers < 1 or self.val_top_k < 1 or self.val_episodes < 1:
            raise ValueError("workers, val_top_k and val_episodes must be >= 1")
        if self.eval_episodes < 0:
            raise ValueError(f"eval_episodes must be >= 0, got {self.eval_episodes}")


def check_writable(path: Path, what: str) -> None:
    """ValueError naming WHAT when PATH cannot be written (checked before hours of work)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        probe = path.parent / f".{path.name}.probe"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise ValueError(f"{what} '{path}' cannot be written: {exc.strerror or exc}") from None


class TunerCLI:
    """The parser of a tuner: options of CONFIG_CLS (section 'config') and of RunOptions
    (section 'run'), each defaulting to the dataclass's value (named in the help)."""

    def __init__(self, config_cls, description: str, prog_name: str):
        self.config_cls, self.prog_name = config_cls, prog_name
        self.parser = argparse.ArgumentParser(
            description=description, formatter_class=argparse.RawDescriptionHelpFormatter
        )
        study, invocation = config_options(config_cls, "config"), config_options(RunOptions, "run")
        add_config_options(self.parser, study, f"the study ({config_cls.__name__})", config_cls())
        add_config_options(self.parser, invocation, "this invocation (RunOptions)", RunOptions())
        self.options = study + invocation

    def as_options(self, message: str) -> str:
        """MESSAGE (a config's ValueError) with the field names written as their options."""
        for opt in self.options:
            message = re.sub(rf"(?<![\w.-]){re.escape(opt.field)}(?![\w-])", opt.flag, message)
        return message

    def parse(self, argv=None, extra_check=None):
        """(config, RunOptions, args) of ARGV; a bad value is a usage error (exit 2, one line
        naming the option) before any trial runs. EXTRA_CHECK(cfg) may raise ValueError."""
        args = self.parser.parse_args(argv)
        given = config_overrides(args, self.options)
        try:
            cfg = self.config_cls(**given.get("config", {}))
            run = RunOptions(**given.get("run", {}))
            cfg.check()
            run.check()
        except ValueError as exc:
            self.parser.error(self.as_options(str(exc)))
        try:
            load_vehicle(cfg.vehicle)
        except ValueError as exc:
            self.parser.error(f"--vehicle: {exc}")
        try:
            if cfg.storage:
                check_storage_url(cfg.storage)
            if run.out:
                check_writable(Path(run.out), "--out")
            if extra_check is not None:
                extra_check(cfg)
        except ValueError as exc:
            self.parser.error(str(exc))
        return cfg, run, args


@dataclass(frozen=True)
class TuningOutcome:
    """What a tuning invocation found: the chosen trial's parameters and its provenance
    (training.trial_selection.choose_trial: selection_metadata, plus 'eval' when measured)."""

    params: dict
    metadata: dict


def run_tuning(problem, run: RunOptions, command: str) -> TuningOutcome:
    """Tune PROBLEM (resuming its study), choose on 'val', measure held-out; the metadata
    records COMMAND and the wall time of this invocation."""
    cfg = problem.cfg
    start = time.monotonic()
    if run.fail_stale:
        print(f"marked {fail_stale_trials(tuning.open_study(cfg))} stale trial(s) FAIL")
    try:  # before the invocation is recorded: a refused one leaves the study as it was
        tuning.check_study_space(tuning.open_study(cfg), problem.space)
    except ValueError as exc:
        print(f"tune: ERROR: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    trial_selection.record_invocation(cfg, command)
    study = tuning.tune(problem, workers=run.workers, progress=not run.no_progress)
    trial_selection.record_wall_time(study, time.monotonic() - start)
    params, metadata = trial_selection.choose_trial(
        problem, study, command, run.val_top_k, run.val_episodes, run.eval_episodes, start
    )
    return TuningOutcome(params, metadata)


def summary_line(metadata: dict, out) -> str:
    held_out = (
        f"; held-out eval reward {metadata['eval']['reward_mean']:.4f} "
        f"({metadata['eval']['failures']} failures)"
        if "eval" in metadata
        else ""
    )
    return (
        f"chosen trial {metadata['trial']} (tune {metadata['objective']:.4f}, val "
        f"{metadata['val_reward']:.4f}){held_out} -> {out}"
    )
