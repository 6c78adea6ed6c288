"""After a study has its trials (training/tuning.py): the shipped choice, the best of the
VAL_TOP_K best trials re-scored on 'val' episodes; its metrics on held-out 'eval' episodes
(reported, never used to choose); and its provenance (study, objective, episodes, sampler,
command history, commit, date and wall times) for the parameter file."""

import datetime as _dt
import time

import optuna

from quad_eval.metrics import summarize
from quad_eval.objective import ObjectiveConfig
from quad_eval.run_metadata import commit_label
from training import optuna_storage as storage
from training.tuning import TuningConfig, open_study, scores

VAL_TOP_K = 5
"""The best trials on the tuning episodes that are re-scored on 'val' episodes to choose one."""
VAL_EPISODES = 256
EVAL_EPISODES = 1000
"""Held-out 'eval' episodes (seed 0) whose metrics go into the parameter file (reported only)."""
OBJECTIVE_NAME = "mean average reward (r/dt, delta_p = 0.1, squared kernel)"


def record_invocation(cfg: TuningConfig, command: str) -> None:
    """Append COMMAND to the study's command history (a resumed study keeps every one)."""
    study = open_study(cfg)
    study.set_user_attr("commands", list(study.user_attrs.get("commands", [])) + [command])


def record_wall_time(study: optuna.Study, seconds: float) -> None:
    """Add SECONDS to the study's tuning wall time (summed over its invocations)."""
    total = float(study.user_attrs.get("tuning_wall_time_s", 0.0)) + seconds
    study.set_user_attr("tuning_wall_time_s", total)


def trial_params(problem, trial: optuna.trial.FrozenTrial) -> dict:
    """The parameter set of a trial, in the space's order."""
    return {name: trial.params[name] for name in problem.space.names}


def choose_on_val(
    problem, study: optuna.Study, top_k: int = VAL_TOP_K, episodes: int = VAL_EPISODES
) -> tuple[optuna.trial.FrozenTrial, dict]:
    """Re-score the study's top_k trials (by tuning objective) on `episodes` validation
    episodes (purpose 'val', seed cfg.seed) and return the best one with {trial: val reward}."""
    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    top = sorted(complete, key=lambda t: t.value, reverse=True)[:top_k]
    values = scores(
        problem, [trial_params(problem, t) for t in top], problem.cfg.condition("val", episodes)
    )
    best = max(range(len(top)), key=lambda i: values[i])
    return top[best], {t.number: round(v, 6) for t, v in zip(top, values, strict=True)}


def held_out(problem, params, episodes: int = EVAL_EPISODES, seed: int = 0) -> dict:
    """Summary of PARAMS on `episodes` 'eval' episodes (seed) under the tuning conditions:
    reported in the parameter file, never used to choose."""
    cfg = problem.cfg
    out = summarize(problem.metrics(params, cfg.condition("eval", episodes, seed)))
    out.update(
        {
            "purpose": "eval",
            "seed": seed,
            "task": cfg.task,
            "dynamics": cfg.dynamics,
            "dr": cfg.dr,
            "delta_p": ObjectiveConfig().delta_p,
        }
    )
    return out


def selection_metadata(
    problem,
    study: optuna.Study,
    best: optuna.trial.FrozenTrial,
    val_scores: dict,
    command: str,
    top_k: int,
    val_episodes: int,
    elapsed_s: float | None = None,
) -> dict:
    """The provenance of a chosen trial: study, objective, the 'val' choice, the episodes,
    sampler, precision, command, commit, date and wall times."""
    cfg = problem.cfg
    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    md = {
        "study": cfg.study_name(),
        "storage": cfg.storage_url(),
        "trial": best.number,
        "objective": float(best.value),
        "objective_name": OBJECTIVE_NAME,
        "best_tune_trial": study.best_trial.number,
        "best_tune_objective": study.best_value,
        "selection": f"best 'val' reward ({val_episodes} episodes, seed {cfg.seed}) of the "
        f"{top_k} best trials on the tuning episodes",
        "val_rewards": val_scores,
        "val_reward": val_scores[best.number],
        "trials_completed": len(complete),
        "episodes": cfg.episodes,
        "episode_seed": cfg.seed,
        "episode_purpose": "tune",
        "steps": cfg.steps,
        "batch": cfg.batch,
        "sampler": storage.sampler_label(cfg.seed),
        "dtype": cfg.dtype,
        "device": cfg.device,
        "command": command,
        "commit": commit_label(),
        "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }
    if elapsed_s is not None:
        md["wall_time_s"] = round(elapsed_s, 1)
    tuning_s = study.user_attrs.get("tuning_wall_time_s")
    if tuning_s is not None:
        md["tuning_wall_time_s"] = round(tuning_s, 1)  # all invocations' trials
    history = study.user_attrs.get("commands")
    if history and history != [command]:
        md["command_history"] = list(history)  # a resumed study: every invocation
    return md


def choose_trial(
    problem,
    study: optuna.Study,
    command: str,
    top_k: int = VAL_TOP_K,
    val_episodes: int = VAL_EPISODES,
    eval_episodes: int = EVAL_EPISODES,
    started: float | None = None,
) -> tuple[dict, dict]:
    """(parameters, provenance) of a tuned STUDY's shipped choice: the best of its top_k trials
    on val_episodes 'val' episodes (choose_on_val), its selection_metadata (wall_time_s: from
    STARTED, a time.monotonic(), to the choice) and, unless eval_episodes is 0, 'eval': its
    held-out summary."""
    best, val_scores = choose_on_val(problem, study, top_k, val_episodes)
    params = trial_params(problem, best)
    elapsed_s = None if started is None else time.monotonic() - started
    metadata = selection_metadata(
        problem, study, best, val_scores, command, top_k, val_episodes, elapsed_s
    )
    if eval_episodes > 0:
        metadata["eval"] = held_out(problem, params, eval_episodes)
    return params, metadata
