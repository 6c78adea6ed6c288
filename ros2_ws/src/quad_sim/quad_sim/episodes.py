"""Episodes as a pure function of (task, seed, episode index, purpose).

Every random number of an episode is a counter-based hash of (purpose, task, seed, index,
slot), computed in numpy float64 on the CPU and only then cast and moved. So episode k is
bit-identical whether drawn alone or in a batch of 4096, on CPU or CUDA, in the batched
simulator, in a ROS node or in the analysis of a bag. Different purposes ('eval', 'val', 'tune',
'train') hash differently, so evaluation episodes never coincide with the episodes anything was
optimised or chosen on.
"""

from dataclasses import dataclass

import numpy as np
import torch

from quad_sim.rotation import quat_to_matrix, yaw_to_quat
from quad_sim.state import DR_FACTORS, Plant, State, make_plant, make_state
from quad_sim.tasks import TaskSpec, Trajectory, get_task
from quad_sim.vehicles import VehicleParams

PURPOSES = {"eval": 1, "tune": 2, "train": 3, "val": 4}
"""The disjoint episode streams (SPEC.md): 'tune' and 'train' optimise (GC tuning, RL training),
'val' chooses (a checkpoint, a recipe, a hyper-parameter), 'eval' is only ever reported."""
_TASK_IDS = {"hover": 11, "lissajous": 12}
"""Hash streams of the tasks (quad_eval.ball uses BALL_STREAM)."""
BALL_STREAM = 21
_MASK64 = np.uint64(0xFFFFFFFFFFFFFFFF)

# Slots of the per-episode random stream (each a uniform in [0, 1)).
_AMP, _FREQ, _PHASE, _OFFSET = 0, 4, 8, 12
_POS0, _VEL0, _YAW0, _OMEGA0, _DR = 16, 19, 22, 23, 26
NUM_SLOTS = _DR + len(DR_FACTORS)


def _splitmix64(x: np.ndarray) -> np.ndarray:
    """The splitmix64 finaliser on uint64 arrays (wrapping arithmetic)."""
    with np.errstate(over="ignore"):
        x = (x + np.uint64(0x9E3779B97F4A7C15)) & _MASK64
        x = ((x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)) & _MASK64
        x = ((x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)) & _MASK64
        return x ^ (x >> np.uint64(31))


def counter_uniforms(
    stream: int, seed: int, indices, num_slots: int, purpose: str = "eval"
) -> np.ndarray:
    """(len(indices), num_slots) float64 uniforms in [0, 1): a counter-based hash of
    (purpose, stream, seed, index, slot). Pure: a row depends only on its own index, so it is
    bit-identical alone or in a batch. `stream` separates the users of the hash (the tasks,
    the ball throws of quad_eval.ball)."""
    if purpose not in PURPOSES:
        raise ValueError(f"episode purpose must be one of {sorted(PURPOSES)}, got '{purpose}'")
    if int(seed) < 0:
        raise ValueError(f"seed must be non-negative, got {seed}")
    idx = np.asarray(indices, dtype=np.int64)
    if (idx < 0).any():
        raise ValueError("episode indices must be non-negative")
    key = _splitmix64(np.array([PURPOSES[purpose] * 1_000_003 + int(stream)], dtype=np.uint64))
    key = _splitmix64(key ^ np.uint64(int(seed)))
    ep = _splitmix64(key ^ _splitmix64(idx.astype(np.uint64)))
    with np.errstate(over="ignore"):
        counters = (
            ep[:, None]
            + np.arange(num_slots, dtype=np.uint64)[None] * np.uint64(0x632BE59BD9B4E019)
        ) & _MASK64
    bits = _splitmix64(counters) >> np.uint64(11)
    return bits.astype(np.float64) * (1.0 / 2**53)


def episode_uniforms(task: str, seed: int, indices, purpose: str = "eval") -> np.ndarray:
    """(len(indices), NUM_SLOTS) float64 uniforms in [0, 1) of the given episodes."""
    return counter_uniforms(_TASK_IDS[task], seed, indices, NUM_SLOTS, purpose)


@dataclass(frozen=True)
class EpisodeBatch:
    """N episodes: the reference and the initial conditions (tracked point offset etc.)."""

    task: str
    seed: int
    purpose: str
    indices: torch.Tensor
    """(N,) int64 episode indices."""
    trajectory: Trajectory
    position_offset: torch.Tensor
    """(N, 3) initial offset of the tracked point from g(0), m."""
    velocity_offset: torch.Tensor
    """(N, 3) initial velocity of the tracked point minus v_d(0) (world), m/s."""
    yaw: torch.Tensor
    """(N,) initial heading, rad (the vehicle starts level)."""
    omega_b: torch.Tensor
    """(N, 3) initial body angular velocity, rad/s."""
    dr_unit: torch.Tensor
    """(N, 5) uniforms in [-1, 1], one per DR factor (mass, J_xx, J_yy, J_zz, T/W);
    scale = 1 + p u."""

    @property
    def num(self) -> int:
        return self.indices.shape[0]

    def dr_scale(self, level: float) -> torch.Tensor:
        """(N, 5) domain-randomisation factors at level p (0, 0.2, 0.4): U[1-p, 1+p] each."""
        if not 0.0 <= level < 1.0:
            raise ValueError(f"domain randomisation level must be in [0, 1), got {level}")
        return 1.0 + level * self.dr_unit

    def plant(self, vehicle: VehicleParams, dr_level: float = 0.0) -> Plant:
        return make_plant(
            vehicle,
            self.num,
            self.dr_scale(dr_level),
            device=self.indices.device,
            dtype=self.velocity_offset.dtype,
        )

    def initial_state(self, plant: Plant, track_ee: bool | None = None) -> State:
        """Initial COM state (SPEC.md, as in the authors' code): the tracked point starts at
        p_d(0) + position offset with velocity v_d(0) + velocity offset, level, at the drawn yaw
        and body rate. The tracked point is the end-effector of a manipulator (unless track_ee
        is False), else the COM; the COM state follows from it by rigid-body kinematics,
        p_com = p_ee - R r and v_com = v_ee - R (omega_b x r). Rotors start at hover speed."""
        quat = yaw_to_quat(self.yaw)
        track_ee = bool(plant.ee_offset_b.abs().sum() > 0) if track_ee is None else track_ee
        goal = self.trajectory.derivatives(0.0, 1)
        position = goal[:, 0, :3] + self.position_offset
        velocity = goal[:, 1, :3] + self.velocity_offset
        if track_ee:
            rot = quat_to_matrix(quat)
            offset = plant.ee_offset_b.expand_as(self.omega_b)
            position = position - rot @ plant.ee_offset_b
            spin = torch.linalg.cross(self.omega_b, offset)
            velocity = velocity - (rot @ spin[..., None])[..., 0]
        return make_state(position, velocity, quat, self.omega_b, plant.hover_rotor_speed())

    def index(self, idx) -> "EpisodeBatch":
        return EpisodeBatch(
            self.task,
            self.seed,
            self.purpose,
            self.indices[idx],
            self.trajectory.index(idx),
            self.position_offset[idx],
            self.velocity_offset[idx],
            self.yaw[idx],
            self.omega_b[idx],
            self.dr_unit[idx],
        )


def _scale(u: np.ndarray, lo_hi) -> np.ndarray:
    lo, hi = lo_hi
    return lo + (hi - lo) * u


def make_episodes(
    task: str | TaskSpec,
    seed: int,
    indices,
    purpose: str = "eval",
    device=None,
    dtype=torch.float32,
) -> EpisodeBatch:
    """Episodes `indices` of (task, seed, purpose); the same numbers on every device and batch."""
    spec = get_task(task) if isinstance(task, str) else task
    idx = np.atleast_1d(np.asarray(indices, dtype=np.int64))
    u = episode_uniforms(spec.name, seed, idx, purpose)

    def per_component(slot, ranges):
        pos, yaw = ranges
        return np.concatenate(
            (_scale(u[:, slot : slot + 3], pos), _scale(u[:, slot + 3 : slot + 4], yaw)), 1
        )

    def t(a):
        return torch.as_tensor(a, dtype=torch.float64).to(device=device, dtype=dtype)

    traj = Trajectory(
        amplitude=t(per_component(_AMP, spec.amplitude)),
        frequency=t(per_component(_FREQ, spec.frequency)),
        phase=t(_scale(u[:, _PHASE : _PHASE + 4], spec.phase)),
        offset=t(per_component(_OFFSET, spec.offset)),
    )
    return EpisodeBatch(
        task=spec.name,
        seed=int(seed),
        purpose=purpose,
        indices=torch.as_tensor(idx, device=device),
        trajectory=traj,
        position_offset=t(_scale(u[:, _POS0 : _POS0 + 3], spec.init_position_offset)),
        velocity_offset=t(_scale(u[:, _VEL0 : _VEL0 + 3], spec.init_velocity_offset)),
        yaw=t(_scale(u[:, _YAW0], spec.init_yaw)),
        omega_b=t(_scale(u[:, _OMEGA0 : _OMEGA0 + 3], spec.init_angular_velocity)),
        dr_unit=t(_scale(u[:, _DR:NUM_SLOTS], (-1.0, 1.0))),
    )
