"""The six experiments of SPEC.md and the project's two (motor lag, training seeds): what each
evaluates, on which conditions, and which paired comparisons its report states.

A *cell* is (model, setting); every cell of an experiment runs on the same 'eval' episodes
(seed, indices), so any two cells are paired episode by episode. Names follow SPEC.md:
GC-Man-Liss-FF and GC-Man-Hover-FF are the one hand-tuned set GC-Man (there is one Man set per
vehicle, used on every task). In the transient and ball experiments GC is GC-Opt-Hover-None:
hover-tuned, with the same reference information (None) as RL-EE and RL-COM.
"""

from dataclasses import dataclass

from quad_eval.experiments.models import ModelRef

AM, QUAD = "aerial_manipulator", "quadrotor"


@dataclass(frozen=True)
class Setting:
    """What a table column varies: vehicle, task ('lissajous' | 'hover' | 'ball'), dynamics,
    DR level, motor lag. The runner makes it a quad_eval.evaluation.Condition with the run's
    episodes (RunOptions)."""

    vehicle: str
    task: str
    dynamics: str = "simple"
    dr_level: float = 0.0
    motor_time_constant: float | None = None
    """tau_m of the simulated motors (s; Realistic dynamics), None: the vehicle's (17 ms)."""

    @property
    def _lag(self) -> str:
        tau = self.motor_time_constant
        return "" if tau is None else f" · τ_m {1000 * tau:g} ms"

    @property
    def name(self) -> str:
        return (
            f"{self.vehicle} · {self.task} · {self.dynamics} · DR {100 * self.dr_level:.0f} %"
            + self._lag
        )

    @property
    def brief(self) -> str:
        return f"{self.task}, {self.dynamics}, DR {100 * self.dr_level:.0f} %" + self._lag.replace(
            " · ", ", "
        )

    @property
    def short(self) -> str:
        """File-name friendly name."""
        tau = self.motor_time_constant
        return f"{self.vehicle}-{self.task}-{self.dynamics}-dr{100 * self.dr_level:.0f}" + (
            "" if tau is None else f"-tau{1000 * tau:g}ms"
        )


@dataclass(frozen=True)
class Comparison:
    """A paired comparison of cell a with cell b (same episodes): 'a vs b' or, for a change
    between training and evaluation conditions, the same model under two conditions."""

    a: tuple
    """(ModelRef, Setting)."""
    b: tuple
    what: str
    """What the comparison is about, e.g. 'RL vs GC, Opt-Liss-FF'."""


@dataclass(frozen=True)
class Experiment:
    name: str
    title: str
    spec: str
    """What SPEC.md asks for (one paragraph)."""
    cells: tuple
    """(ModelRef, Setting) pairs, table order."""
    comparisons: tuple

    @property
    def models(self) -> list:
        out = []
        for m, _ in self.cells:
            if m not in out:
                out.append(m)
        return out

    @property
    def conditions(self) -> list:
        out = []
        for _, c in self.cells:
            if c not in out:
                out.append(c)
        return out


def gc(
    label, vehicle, name, task="lissajous", dynamics="simple", dr_level=0.0, **options
) -> ModelRef:
    return ModelRef(
        label, "gc", vehicle, name, task, dynamics, dr_level, tuple(sorted(options.items()))
    )


def rl(
    label, vehicle, name, task="lissajous", dynamics="simple", dr_level=0.0, made_by=""
) -> ModelRef:
    return ModelRef(label, "rl", vehicle, name, task, dynamics, dr_level, made_by=made_by)


# --------------------------------------------------------------------------- 1. ablation
ABLATION_MODELS = (
    rl("RL-Opt-Liss-FF", AM, "RL-Opt-Liss-FF"),
    gc("GC-Man-Liss-FF", AM, "GC-Man"),
    gc("GC-Opt-Liss-FF", AM, "GC-Opt-Liss-FF"),
    rl("RL-Opt-Hover-FF", AM, "RL-Opt-Hover-FF", "hover"),
    gc("GC-Opt-Hover-FF", AM, "GC-Opt-Hover-FF", "hover"),
    rl("RL-Opt-Liss-None", AM, "RL-Opt-Liss-None"),
    gc("GC-Opt-Liss-None", AM, "GC-Opt-Liss-None"),
    gc("GC-Opt-Liss-None-w0", AM, "GC-Opt-Liss-None", ff_derivatives="zero"),
    gc("GC-Opt-Liss-PID", AM, "GC-Opt-Liss-PID"),
    gc("GC-Opt-Liss-PID-Authors", AM, "GC-Opt-Liss-PID-Authors"),
    gc("GC-Man-Hover-FF", AM, "GC-Man", "hover"),
    rl("RL-Opt-Hover-None", AM, "RL-Opt-Hover-None-EE", "hover"),
    gc("GC-Opt-Hover-None", AM, "GC-Opt-Hover-None", "hover"),
    gc("GC-Opt-Hover-None-w0", AM, "GC-Opt-Hover-None", "hover", ff_derivatives="zero"),
    gc("GC-Opt-Hover-PID", AM, "GC-Opt-Hover-PID", "hover"),
    gc("GC-Opt-Hover-PID-Authors", AM, "GC-Opt-Hover-PID-Authors", "hover"),
)
"""SPEC.md's twelve ablation models, in its order (RL observes the end-effector), and after each
GC-Opt-*-None set the same gains with the authors' None rates, w_d = dw_d = 0 ('-w0'; the
project's None derives them from the feedback terms with a_d = j_d = 0), and after each
GC-Opt-*-PID set the authors' PID ('-Authors', tuned alike: position and attitude integrals, no
anti-windup)."""


def tags(label: str) -> dict:
    """SPEC tags of a label 'GC-Opt-Liss-FF' -> controller, optimisation, data, reference."""
    parts = label.split("-")
    return {
        "controller": parts[0],
        "optimisation": parts[1],
        "data": parts[2],
        "reference": parts[3],
    }


def _ablation() -> Experiment:
    by = {m.label: m for m in ABLATION_MODELS}
    conds = (Setting(AM, "lissajous"), Setting(AM, "hover"))
    cells = tuple((m, c) for c in conds for m in ABLATION_MODELS)
    pairs = [
        ("RL-Opt-Liss-FF", "GC-Opt-Liss-FF", "RL vs GC (Opt, Liss, FF)"),
        ("RL-Opt-Hover-FF", "GC-Opt-Hover-FF", "RL vs GC (Opt, Hover, FF)"),
        ("RL-Opt-Liss-None", "GC-Opt-Liss-None", "RL vs GC (Opt, Liss, None)"),
        ("RL-Opt-Hover-None", "GC-Opt-Hover-None", "RL vs GC (Opt, Hover, None)"),
        ("GC-Opt-Liss-FF", "GC-Man-Liss-FF", "optimisation: Opt vs Man (GC, Liss, FF)"),
        ("GC-Opt-Hover-FF", "GC-Man-Hover-FF", "optimisation: Opt vs Man (GC, Hover, FF)"),
        ("GC-Opt-Liss-FF", "GC-Opt-Hover-FF", "data: Liss vs Hover (GC, Opt, FF)"),
        ("RL-Opt-Liss-FF", "RL-Opt-Hover-FF", "data: Liss vs Hover (RL, Opt, FF)"),
        ("GC-Opt-Liss-FF", "GC-Opt-Liss-None", "reference: FF vs None (GC, Opt, Liss)"),
        ("RL-Opt-Liss-FF", "RL-Opt-Liss-None", "reference: FF vs None (RL, Opt, Liss)"),
        ("GC-Opt-Liss-FF", "GC-Opt-Liss-PID", "reference: FF vs PID (GC, Opt, Liss)"),
        ("GC-Opt-Liss-None", "GC-Opt-Liss-PID", "reference: None vs PID (GC, Opt, Liss)"),
        ("GC-Opt-Liss-None", "GC-Opt-Liss-None-w0", "None rates: derived vs zero (GC, Opt, Liss)"),
        (
            "GC-Opt-Hover-None",
            "GC-Opt-Hover-None-w0",
            "None rates: derived vs zero (GC, Opt, Hover)",
        ),
        ("GC-Opt-Liss-PID", "GC-Opt-Liss-PID-Authors", "PID: project vs authors' (GC, Opt, Liss)"),
        (
            "GC-Opt-Hover-PID",
            "GC-Opt-Hover-PID-Authors",
            "PID: project vs authors' (GC, Opt, Hover)",
        ),
    ]
    comps = tuple(
        Comparison((by[a], c), (by[b], c), f"{what}, evaluated on {c.task}")
        for c in conds
        for a, b, what in pairs
    )
    return Experiment(
        "ablation",
        "Ablation (aerial manipulator)",
        "SPEC.md experiment 1: the twelve models evaluated on Lissajous and on Hover (aerial "
        "manipulator, end-effector tracked), plus each GC-Opt-*-None set with the authors' None "
        "rates (-w0: w_d = dw_d = 0; the project's None derives them from the feedback terms "
        "with a_d = j_d = 0), and each GC-Opt-*-PID set beside the authors' PID tuned alike "
        "(-Authors: position and attitude-error integrals from t = 0, no anti-windup), reward, "
        "position RMSE, yaw RMSE; and the "
        "normalised gap to the maximum reward, (15 - reward) / 15, median and IQR, grouped by "
        "optimisation, data and reference information. The project's PID (position integral "
        "with anti-windup, |K_i int(e_p)| <= 0.5 g) is the more robust design: the authors' "
        "integrals keep growing while the wrench saturates (large initial errors, infeasible "
        "stretches of a Lissajous) and must unwind afterwards, which costs reward and can "
        "diverge (compare the failures of the -Authors rows).",
        cells,
        comps,
    )


# --------------------------------------------------------------------------- 2. best of the best
def _best() -> Experiment:
    cells, comps = [], []
    for vehicle in (QUAD, AM):
        c = Setting(vehicle, "lissajous")
        r, g = (
            rl("RL-Opt-Liss-FF", vehicle, "RL-Opt-Liss-FF"),
            gc("GC-Opt-Liss-FF", vehicle, "GC-Opt-Liss-FF"),
        )
        cells += [(r, c), (g, c)]
        comps.append(Comparison((r, c), (g, c), f"RL vs GC (Opt, Liss, FF), {vehicle}"))
    return Experiment(
        "best",
        "Best of the best",
        "SPEC.md experiment 2: RL-Opt-Liss-FF vs GC-Opt-Liss-FF on the quadrotor and the aerial "
        "manipulator, Lissajous: table, and position and yaw error over time (median, IQR).",
        tuple(cells),
        tuple(comps),
    )


# --------------------------------------------------------------------------- seeds of experiment 2
SEEDS = (0, 1, 2)
"""Training seeds of the headline model in the seed experiment (training/campaign.py RUNS)."""


def seed_models() -> list:
    """RL-s0..RL-s2: quadrotor RL-Opt-Liss-FF trained by the campaign with each seed under the
    same plateau rule (shipped as RL-Opt-Liss-FF-s<seed>), then GC-Opt-Liss-FF."""
    models = [
        rl(
            f"RL-s{k}",
            QUAD,
            f"RL-Opt-Liss-FF-s{k}",
            made_by=f"nice -n 19 python -m training.campaign --only RL-Opt-Liss-FF_quadrotor-s{k}",
        )
        for k in SEEDS
    ]
    return models + [gc("GC-Opt-Liss-FF", QUAD, "GC-Opt-Liss-FF")]


def seed_comparison(seed: int) -> str:
    """The `what` of RL-s<seed> vs GC in the seed experiment (claims check it)."""
    return f"RL-s{seed} vs GC (Opt, Liss, FF), quadrotor"


def _seeds() -> Experiment:
    c = Setting(QUAD, "lissajous")
    *rls, g = seed_models()
    return Experiment(
        "seeds",
        "Seeds of the headline (quadrotor)",
        "Best of the best on the quadrotor, repeated over training seeds: RL-Opt-Liss-FF "
        f"trained with seeds {', '.join(map(str, SEEDS))} by the campaign under one plateau "
        "rule (each its best 'val' checkpoint; docs/results/rl.md), each against "
        "GC-Opt-Liss-FF on the same 'eval' episodes. A claim that holds for one seed only is "
        "not a finding: claim 5 checks every seed.",
        tuple((m, c) for m in (*rls, g)),
        tuple(
            Comparison((r, c), (g, c), seed_comparison(k)) for k, r in zip(SEEDS, rls, strict=True)
        ),
    )


# --------------------------------------------------------------------------- 3./4. hover models
HOVER_MODELS = (
    rl("RL-EE", AM, "RL-Opt-Hover-None-EE", "hover"),
    rl("RL-COM", AM, "RL-Opt-Hover-None-COM", "hover"),
    gc("GC", AM, "GC-Opt-Hover-None", "hover"),
)
"""RL-EE, RL-COM and GC of SPEC.md's transient and ball experiments: the hover-trained models,
all with reference information None (GC = GC-Opt-Hover-None)."""


def _hover_comparisons(c: Setting, suffix: str) -> tuple:
    ee, com, g = HOVER_MODELS
    return (
        Comparison((ee, c), (g, c), f"RL-EE vs GC{suffix}"),
        Comparison((com, c), (g, c), f"RL-COM vs GC{suffix}"),
        Comparison((ee, c), (com, c), f"RL-EE vs RL-COM{suffix}"),
    )


def _transient() -> Experiment:
    c = Setting(AM, "hover")
    return Experiment(
        "transient",
        "Transient (hover)",
        "SPEC.md experiment 3: RL-EE, RL-COM and GC on the aerial manipulator, hover goals: "
        "error over time (median, IQR).",
        tuple((m, c) for m in HOVER_MODELS),
        _hover_comparisons(c, ", hover"),
    )


def _ball() -> Experiment:
    c = Setting(AM, "ball")
    return Experiment(
        "ball",
        "Ball catching",
        "SPEC.md experiment 4: every 2 s a ball is thrown from 2 m with horizontal velocity "
        "U[-1, 1] m/s per axis and crosses the catch height 0.5 m after the time-to-catch T; "
        "the crossing point is the goal from the throw on; a catch is the end-effector within "
        "0.04 m horizontally of the ball when it crosses. 100 evaluations x 5 throws per T; "
        "success rate per controller. Choices (quad_sim.ball): RL-EE = RL-Opt-Hover-None-EE, "
        "RL-COM = RL-Opt-Hover-None-COM, GC = GC-Opt-Hover-None (hover-tuned, the same "
        "reference information None); the end-effector starts at rest at (0, 0, 0.5) m, level, "
        "heading 0; every throw leaves from 2 m above the start position (the authors' "
        "geometry; --ball-throws previous throws each from above the previous crossing point); "
        "the goal (crossing point, heading 0) is a constant reference "
        "from the throw on, its horizon repeats it; the end-effector position at the crossing "
        "time is interpolated between control steps. The throws of evaluation e are the same "
        "for every T; the paired tests compare catches per evaluation, pooled over the four "
        "times-to-catch (pairs = (evaluation, T)).",
        tuple((m, c) for m in HOVER_MODELS),
        _hover_comparisons(c, ""),
    )


# --------------------------------------------------------------------------- 5./6. robustness
def _change_experiment(name, title, spec, models, eval_cond, train_cond_of, pairs) -> Experiment:
    cells = [(m, eval_cond) for m in models]
    comps = [Comparison((by_a, eval_cond), (by_b, eval_cond), what) for by_a, by_b, what in pairs]
    for m in models:
        tc = train_cond_of(m)
        if tc != eval_cond:
            cells.append((m, tc))
            comps.append(
                Comparison(
                    (m, eval_cond),
                    (m, tc),
                    f"change of {m.label}: evaluation vs training conditions",
                )
            )
    return Experiment(name, title, spec, tuple(cells), tuple(comps))


def _dr() -> Experiment:
    models, pairs = [], []
    for p in (0, 20, 40):
        suffix = f"-DR{p}" if p else ""
        r = rl(f"RL-{p}", QUAD, f"RL-Opt-Liss-FF{suffix}", dr_level=p / 100)
        g = gc(f"GC-{p}", QUAD, f"GC-Opt-Liss-FF{suffix}", dr_level=p / 100)
        models += [r, g]
        pairs.append((r, g, f"RL-{p} vs GC-{p}, evaluated at DR 20 %"))
    by = {m.label: m for m in models}
    for k in ("RL", "GC"):
        for p in (20, 40):
            pairs.append(
                (
                    by[f"{k}-{p}"],
                    by[f"{k}-0"],
                    f"{k}: DR {p} % vs DR 0 % training, evaluated at DR 20 %",
                )
            )
    return _change_experiment(
        "dr",
        "Domain randomisation",
        "SPEC.md experiment 5: RL and GC (quadrotor, Opt-Liss-FF) optimised at DR 0, 20 and "
        "40 %, all evaluated on episodes drawn from the 20 % distribution; and each model's "
        "change from its training DR level to the 20 % evaluation.",
        models,
        Setting(QUAD, "lissajous", dr_level=0.2),
        lambda m: Setting(QUAD, "lissajous", dr_level=m.dr_level),
        pairs,
    )


def _dynamics_models() -> list:
    """RL-Simple, RL-Realistic, GC-Simple, GC-Realistic (quadrotor, Opt-Liss-FF)."""
    return [
        rl("RL-Simple", QUAD, "RL-Opt-Liss-FF"),
        rl("RL-Realistic", QUAD, "RL-Opt-Liss-FF-Realistic", dynamics="realistic"),
        gc("GC-Simple", QUAD, "GC-Opt-Liss-FF"),
        gc("GC-Realistic", QUAD, "GC-Opt-Liss-FF-Realistic", dynamics="realistic"),
    ]


def _dynamics() -> Experiment:
    models = _dynamics_models()
    rs, rr, gs, gr = models
    pairs = [
        (rs, gs, "RL vs GC, optimised under Simple, evaluated under Realistic"),
        (rr, gr, "RL vs GC, optimised under Realistic, evaluated under Realistic"),
        (rr, rs, "RL: Realistic vs Simple optimisation, evaluated under Realistic"),
        (gr, gs, "GC: Realistic vs Simple optimisation, evaluated under Realistic"),
    ]
    return _change_experiment(
        "dynamics",
        "Realistic dynamics",
        "SPEC.md experiment 6: RL and GC (quadrotor, Opt-Liss-FF) optimised under Simple or "
        "Realistic dynamics, all evaluated under Realistic dynamics; and each model's change "
        "from its training dynamics to Realistic.",
        models,
        Setting(QUAD, "lissajous", "realistic"),
        lambda m: Setting(QUAD, "lissajous", m.dynamics),
        pairs,
    )


LAGS = (0.0, 0.002, 0.005, 0.010, 0.017, 0.030)
"""Motor time constants of the lag-tolerance sweep, s (SPEC.md's value: 17 ms)."""


def _lag() -> Experiment:
    rs, rr, gs, gr = _dynamics_models()
    models = [gs, rs, gr, rr, gc("GC-Man", QUAD, "GC-Man")]
    conds = [Setting(QUAD, "lissajous", "realistic", motor_time_constant=t) for t in LAGS]
    comps = [
        Comparison((a, c), (b, c), f"{what}, {c.brief}")
        for c in conds
        for a, b, what in (
            (rs, gs, "RL vs GC, optimised under Simple"),
            (rr, gr, "RL vs GC, optimised under Realistic"),
        )
    ]
    return Experiment(
        "lag",
        "Motor-lag tolerance (a finding of experiment 6)",
        "The study does not publish the rotor constants of its Realistic experiment. Every "
        "model of experiment 6 and GC-Man (quadrotor, Lissajous) is evaluated under Realistic "
        f"dynamics with the motor time constant tau_m in {', '.join(f'{1000 * t:g}' for t in LAGS)}"
        " ms (SPEC.md: 17 ms; 0: the limit of no lag, rotor saturation and allocation kept); the "
        "controllers keep their nominal model. A model *breaks* at the smallest lag where more "
        "than 1 % of its episodes diverge. Whether any near-optimal Simple-tuned set survives "
        "the lag (3 tuning seeds x their 5 best trials): `bench/lag_robustness.py` -> "
        "[bench/results/lag_robustness.md](../../bench/results/lag_robustness.md).",
        tuple((m, c) for c in conds for m in models),
        tuple(comps),
    )


EXPERIMENTS = {
    e.name: e
    for e in (_ablation(), _best(), _transient(), _ball(), _dr(), _dynamics(), _lag(), _seeds())
}
"""The experiments by name, in SPEC.md's order, then the project's: lag, seeds."""


def get_experiments(name: str) -> list:
    """The experiments named (or all of them for 'all')."""
    if name == "all":
        return list(EXPERIMENTS.values())
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment '{name}': use one of {[*EXPERIMENTS, 'all']}")
    return [EXPERIMENTS[name]]
