"""Run experiments: every (model, condition) cell once, batched, on the shared 'eval' episodes.

Rollouts are cached by (kind, vehicle, file NAME, condition), so a cell two experiments share
(RL-Opt-Liss-FF of the aerial manipulator is in the ablation and in best of the best) runs
once per invocation. Nothing is chosen here: the models are the shipped files, the episodes
are purpose 'eval' (seed, indices 0..N-1)."""

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from quad_eval.controllers import build_controller
from quad_eval.evaluation import Condition, evaluate
from quad_eval.experiments.models import MissingModel, provenance
from quad_eval.experiments.registry import Experiment, Setting
from quad_eval.experiments.stats import TRACKING_MEASURES, comparison_rng, holm, paired_test
from quad_eval.metrics import RMSE_KEYS, EpisodeMetrics, reported_rmse
from quad_eval.objective import ObjectiveConfig
from quad_sim.ball import TIMES_TO_CATCH
from quad_sim.tasks import EPISODE_STEPS
from quad_sim.vehicles import load_vehicle

APPROACH_T = 1.53
"""Time-to-catch (s) of the throws whose approach the ball diagnostic shows (SPEC.md's)."""
AUTHORS_DELTA_P = 0.8
"""The tolerance the authors' evaluation actually scores at: their environment recomputes
delta_p from its curriculum at every step from the process's own step counter, so a fresh
evaluation process of 1000 envs x 500 steps never leaves the first value, 0.8."""


@dataclass(frozen=True)
class RunOptions:
    episodes: int = 1000
    """'eval' episodes per cell (indices 0..N-1)."""
    seed: int = 0
    steps: int = EPISODE_STEPS
    """Control steps per tracking episode."""
    ball_evaluations: int = 100
    """Ball-catching evaluations per time-to-catch (5 throws each)."""
    times_to_catch: tuple = TIMES_TO_CATCH
    ball_throw_origin: str = "start"
    """Ball-catching throw geometry (quad_sim.ball.BallConfig.throw_origin)."""
    delta_p: float = 0.1
    """Position tolerance of the reward every statistic and sentence uses (SPEC.md: 0.1, the
    end of the training curriculum); every cell is also scored at AUTHORS_DELTA_P."""
    device: str = "cpu"
    progress: bool = True

    def __post_init__(self):
        for name in ("episodes", "steps", "ball_evaluations"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        ObjectiveConfig(delta_p=self.delta_p)  # validates it


@dataclass
class ExperimentResult:
    experiment: Experiment
    options: RunOptions
    models: dict
    """vehicle/label -> {kind, vehicle, name, file, sha256} of the models used."""
    missing: list
    """MissingModel of the models skipped (--skip-missing)."""
    metrics: dict = field(default_factory=dict)
    """(model key, Setting) -> EpisodeMetrics (with error history)."""
    ball: dict = field(default_factory=dict)
    """model key -> {T: (E, J) bool catches}."""
    approach: dict = field(default_factory=dict)
    """model key -> (tau (K,) s, along-track error / throw distance (throws, K), throw
    distances (throws,) m) of the throws at APPROACH_T (experiments.ball.along_track)."""
    tests: list = field(default_factory=list)
    """stats.Test of every comparison x measure that could run, Holm-adjusted."""
    skipped: list = field(default_factory=list)
    """Comparisons not run (a model missing): their 'what'."""

    def has(self, model) -> bool:
        return model.key in self.models


class ExperimentEvaluator:
    """Batched evaluation of (model, setting) cells with a cache shared by all the experiments
    of one invocation."""

    def __init__(self, options: RunOptions):
        self.options = options
        self._cache = {}
        self._vehicles = {}
        self.rollouts = 0

    def vehicle(self, name: str):
        if name not in self._vehicles:
            self._vehicles[name] = load_vehicle(name)
        return self._vehicles[name]

    def controller(self, model):
        return build_controller(
            model.kind,
            model.name,
            self.vehicle(model.vehicle),
            device=self.options.device,
            **dict(model.options),
        )

    def condition(self, setting: Setting) -> Condition:
        """The evaluation Condition of a tracking setting: this run's 'eval' episodes, scored at
        delta_p and at AUTHORS_DELTA_P, with the reward's terms."""
        o = self.options
        vehicle = self.vehicle(setting.vehicle)
        if setting.motor_time_constant is not None:  # the simulated motors only
            vehicle = dataclasses.replace(vehicle, motor_time_constant=setting.motor_time_constant)
        return Condition(
            vehicle,
            setting.task,
            setting.dynamics,
            setting.dr_level,
            "eval",
            o.seed,
            o.episodes,
            o.steps,
            objective=ObjectiveConfig(delta_p=o.delta_p),
            also_delta_p=(AUTHORS_DELTA_P,),
            keep_terms=True,
            device=o.device,
        )

    def metrics(self, model, cond: Setting) -> EpisodeMetrics:
        key = (model.kind, model.vehicle, model.name, model.options, cond)
        if key not in self._cache:
            result = evaluate(
                self.controller(model),
                self.condition(cond),
                keep_history=True,
                progress=self._bar(f"{model.label} @ {cond.name}", self.options.steps),
            )
            self._close()
            self._cache[key] = result.metrics
            self.rollouts += 1
        return self._cache[key]

    def catches(self, model, cond: Setting) -> dict:
        key = (model.kind, model.vehicle, model.name, model.options, cond, "ball")
        if key not in self._cache:
            from quad_eval.experiments.ball import evaluate_ball

            o = self.options
            self._cache[key] = evaluate_ball(
                self.controller(model),
                self.vehicle(cond.vehicle),
                o.times_to_catch,
                o.ball_evaluations,
                o.seed,
                device=o.device,
                throw_origin=o.ball_throw_origin,
                progress=self._bar(f"{model.label} @ ball", None),
            )
            self._close()
            self.rollouts += 1
        return self._cache[key]

    def approach(self, model, cond: Setting) -> tuple:
        key = (model.kind, model.vehicle, model.name, model.options, cond, "approach")
        if key not in self._cache:
            from quad_eval.experiments.ball import along_track, fly_ball

            o = self.options
            times, paths, throws = fly_ball(
                self.controller(model),
                self.vehicle(cond.vehicle),
                [APPROACH_T],
                o.ball_evaluations,
                o.seed,
                device=o.device,
                throw_origin=o.ball_throw_origin,
            )
            self._cache[key] = along_track(times, paths[0], throws[0])
            self.rollouts += 1
        return self._cache[key]

    _active = None

    def _bar(self, desc: str, total):
        if not self.options.progress:
            return None
        from tqdm import tqdm

        self._active = tqdm(total=total, desc=desc, unit="step", leave=False)

        def update(k, n):
            if self._active.total is None:
                self._active.total = n
            self._active.update(1)

        return update

    def _close(self):
        if self._active is not None:
            self._active.close()
            self._active = None


def per_episode(result: ExperimentResult, cell, measure: str) -> np.ndarray:
    """(N,) values of a measure for cell (model, condition); ball: catches per evaluation,
    over every time-to-catch (T-major)."""
    model, cond = cell
    if cond.task == "ball":
        per_t = result.ball[model.key]
        return np.concatenate([per_t[t].sum(1).astype(np.float64) for t in sorted(per_t)])
    metrics = result.metrics[(model.key, cond)]
    if measure in RMSE_KEYS:  # a failed episode's RMSE is undefined: its pairs are left out
        return reported_rmse(metrics, measure).numpy()
    return getattr(metrics, measure).double().cpu().numpy()


def run_experiment(exp: Experiment, evaluator: ExperimentEvaluator) -> ExperimentResult:
    """Evaluate every cell whose model is shipped (the caller has dealt with missing ones)."""
    found, missing = provenance(exp.models)
    res = ExperimentResult(exp, evaluator.options, found, missing)
    for model, cond in exp.cells:
        if not res.has(model):
            continue
        if cond.task == "ball":
            res.ball[model.key] = evaluator.catches(model, cond)
            res.approach[model.key] = evaluator.approach(model, cond)
        else:
            res.metrics[(model.key, cond)] = evaluator.metrics(model, cond)
    tests = []
    ball = any(c.task == "ball" for c in exp.conditions)
    measures = ("catches",) if ball else TRACKING_MEASURES
    for comp in exp.comparisons:
        if not (res.has(comp.a[0]) and res.has(comp.b[0])):
            res.skipped.append(comp.what)
            continue
        for measure in measures:
            a = per_episode(res, comp.a, measure)
            b = per_episode(res, comp.b, measure)
            rng = comparison_rng(evaluator.options.seed, f"{exp.name}/{comp.what}/{measure}")
            names = [m.label for m, _ in (comp.a, comp.b)]
            if comp.a[0] == comp.b[0]:  # a change of one model between two conditions
                names = [f"{m.label} ({c.brief})" for m, c in (comp.a, comp.b)]
            t = paired_test(*names, measure, a, b, rng)
            tests.append((comp, measure, t))
    adjusted = holm([t for _, _, t in tests])
    res.tests = [(c, m, t) for (c, m, _), t in zip(tests, adjusted, strict=True)]
    return res


def missing_models(experiments) -> list:
    """Every MissingModel of the experiments (each model once)."""
    seen, out = set(), []
    for exp in experiments:
        for m in exp.models:
            if m.key in seen:
                continue
            seen.add(m.key)
            try:
                m.path()
            except MissingModel as exc:
                out.append(exc)
    return out
