"""The two launches of one batched closed-loop control step (quad_eval.rollout and the RL
environment use them; the kernels are quad_eval.closed_loop_kernels):

* `observe_window`: the reference window at t and the COM / end-effector kinematics, i.e.
  quad_sim.control_interface.observe(state, ee_offset_b, trajectory.window(t, ...), t);
* `step_and_score`: quad_sim.dynamics.step, then quad_sim.state.point_state of the tracked
  point and quad_eval.objective.tracking_errors against g(t_next), g'(t_next).

Each equals the composition of the separate kernels it replaces (same Warp functions;
tests/quad_eval/test_closed_loop_kernel.py), in one launch instead of three or four.
"""

import torch

from quad_eval.objective import StepErrors
from quad_sim.control_interface import Observation
from quad_sim.dynamics import DynamicsConfig, plant_args
from quad_sim.state import Plant, PointState, State
from quad_sim.tasks import ReferenceWindow, Trajectory
from quad_sim.warp_core import Kernel, as_dtype


def _kernels():
    from quad_eval import closed_loop_kernels

    return closed_loop_kernels


_OBSERVE = Kernel(lambda: _kernels().observe_kernel)
_STEP_SCORE = Kernel(lambda: _kernels().step_score_kernel)


def point_views(out: torch.Tensor) -> PointState:
    """PointState views of a packed (N, 19) point (state_kernels.write_point)."""
    return PointState(
        out[:, 0:3], out[:, 3:6], out[:, 6], out[:, 7:10], out[:, 10:19].unflatten(1, (3, 3))
    )


def observe_window(
    state: State,
    ee_offset_b: torch.Tensor,
    trajectory: Trajectory,
    t: torch.Tensor,
    horizon: int,
    dt: float,
    with_ee: bool | None = None,
) -> Observation:
    """The Observation at times t (N,) s: window of `horizon` goals spaced dt (s), COM and
    end-effector (body offset ee_offset_b, m) kinematics. with_ee: whether the end-effector
    differs from the COM (default: ee_offset_b is non-zero; pass it to skip that check)."""
    x = state.position_w
    n, dtype, device = x.shape[0], x.dtype, x.device
    if with_ee is None:
        with_ee = bool(ee_offset_b.abs().sum() > 0)
    goals = torch.empty(n, horizon + 1, 4, dtype=dtype, device=device)
    rate = torch.empty(n, 4, dtype=dtype, device=device)
    points = torch.empty(2 if with_ee else 1, n, 19, dtype=dtype, device=device)
    _OBSERVE.launch(
        n,
        dtype,
        device,
        **trajectory.kernel_args(),
        t=t,
        horizon=int(horizon),
        dt=float(dt),
        **state.kernel_args(),
        ee_offset_b=as_dtype(ee_offset_b, dtype),
        with_ee=int(with_ee),
        goals=goals,
        rate=rate,
        com=points[0],
        ee=points[-1],
    )
    com = point_views(points[0])
    return Observation(
        state, com, point_views(points[1]) if with_ee else com, ReferenceWindow(goals, rate), t
    )


def step_and_score(
    plant: Plant,
    state: State,
    command: torch.Tensor,
    config: DynamicsConfig,
    substeps: int,
    trajectory: Trajectory,
    t_next: torch.Tensor,
    tracked_offset_b: torch.Tensor,
) -> tuple[State, PointState, StepErrors]:
    """`substeps` physics steps under the held command (N, 4), then the tracked point (body
    offset tracked_offset_b, m) and its errors against the reference at t_next (N,) s:
    (state, point, errors) as dynamics.step, state.point_state and objective.tracking_errors
    would give them."""
    x = state.position_w
    n, dtype, device = x.shape[0], x.dtype, x.device
    out = torch.empty(n, 17 + 19 + 10, dtype=dtype, device=device)
    failed = torch.empty(n, dtype=torch.bool, device=device)
    _STEP_SCORE.launch(
        n,
        dtype,
        device,
        **plant_args(plant, config.dt),
        **trajectory.kernel_args(),
        **state.kernel_args(rotor=True),
        command=as_dtype(command, dtype),
        realistic=int(config.model == "realistic"),
        substeps=int(substeps),
        t_next=t_next,
        tracked_b=as_dtype(tracked_offset_b, dtype),
        out=out[:, :17],
        failed_out=failed,
        point=out[:, 17:36],
        errors=out[:, 36:46],
    )
    new = State(out[:, 0:3], out[:, 3:6], out[:, 6:10], out[:, 10:13], out[:, 13:17], failed)
    e = out[:, 36:46]
    return new, point_views(out[:, 17:36]), StepErrors(e[:, 0:3], e[:, 3], e[:, 4:7], e[:, 7:10])
