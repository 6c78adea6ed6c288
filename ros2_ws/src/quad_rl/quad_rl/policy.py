"""Policy network and its file format (no rsl_rl or rclpy needed to run a policy).

A policy file is a `torch.save`d dict (loaded with weights_only=True):

    {"format": "quad_rl.policy", "version": 1,
     "network": {"hidden_dims": [...], "activation": "elu", "obs_size": 61, "num_actions": 4},
     "state_dict": {...},          # PolicyNetwork: obs normaliser + MLP (rsl_rl layout)
     "metadata": {...}}            # observation layout, action scaling, vehicle, task, ...

`metadata` holds at least: "observation" (ObservationLayout.to_dict()), "action"
(ActionScaling.to_dict()), "vehicle" (vehicle_to_dict), "task", "dynamics", "dr_level",
"config" (the training config), "command", "commit", "eval" (held-out metrics).
"""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from quad_rl.action import NUM_ACTIONS
from quad_rl.observation import ObservationLayout
from quad_sim.atomic_file import atomic_write

FORMAT = "quad_rl.policy"
VERSION = 1
SUFFIX = ".pt"
ACTIVATIONS = {"elu": nn.ELU, "relu": nn.ReLU, "tanh": nn.Tanh}


class PolicyNetwork(nn.Module):
    """Deterministic actor: a = MLP((obs - mean) / (std + eps)).

    The parameter names match rsl_rl's MLPModel ("obs_normalizer._mean", "mlp.0.weight", ...),
    so an actor state dict from training loads directly."""

    def __init__(
        self,
        obs_size: int,
        hidden_dims,
        activation: str = "elu",
        num_actions: int = NUM_ACTIONS,
        norm_eps: float = 1e-2,
    ):
        super().__init__()
        if activation not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {sorted(ACTIVATIONS)}, got '{activation}'")
        self.obs_size, self.num_actions = int(obs_size), int(num_actions)
        self.hidden_dims, self.activation = [int(h) for h in hidden_dims], activation
        self.norm_eps = norm_eps
        self.obs_normalizer = _Normalizer(self.obs_size)
        layers, width = [], self.obs_size
        for h in self.hidden_dims:
            layers += [nn.Linear(width, h), ACTIVATIONS[activation]()]
            width = h
        layers.append(nn.Linear(width, self.num_actions))
        self.mlp = nn.Sequential(*layers)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        n = self.obs_normalizer
        return self.mlp((obs - n._mean) / (n._std + self.norm_eps))


class NumpyMLP:
    """The same deterministic actor in plain numpy, in the network's precision (a float64
    controller computes in float64, so a node's batch-1 path equals the batched torch path),
    for low-latency batch-1 calls: eager torch costs ~10 µs per op, numpy matmuls of this size
    ~1-2 µs."""

    def __init__(self, network: PolicyNetwork):
        sd = {k: v.detach().cpu().numpy() for k, v in network.state_dict().items()}
        self.dtype = sd["mlp.0.weight"].dtype
        self.mean = sd["obs_normalizer._mean"][0].astype(self.dtype)
        self.inv_std = (1.0 / (sd["obs_normalizer._std"][0] + network.norm_eps)).astype(self.dtype)
        linears = [m for m in network.mlp if isinstance(m, nn.Linear)]
        self.layers = [
            (lin.weight.detach().cpu().numpy().T.copy(), lin.bias.detach().cpu().numpy().copy())
            for lin in linears
        ]
        if network.activation != "elu":
            raise ValueError("NumpyMLP implements the ELU network only")

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = (obs.astype(self.dtype, copy=False) - self.mean) * self.inv_std
        for w, b in self.layers[:-1]:
            x = x @ w + b
            x = np.where(x > 0, x, np.expm1(np.minimum(x, 0)))
        w, b = self.layers[-1]
        return x @ w + b


class _Normalizer(nn.Module):
    """Buffers of rsl_rl's EmpiricalNormalization (identity when never updated)."""

    def __init__(self, size: int):
        super().__init__()
        self.register_buffer("_mean", torch.zeros(1, size))
        self.register_buffer("_var", torch.ones(1, size))
        self.register_buffer("_std", torch.ones(1, size))
        self.register_buffer("count", torch.tensor(0, dtype=torch.long))


@dataclass
class Policy:
    """A loaded policy: the network plus its metadata."""

    network: PolicyNetwork
    metadata: dict
    path: Path | None = None

    @property
    def layout(self) -> ObservationLayout:
        return ObservationLayout.from_dict(self.metadata["observation"])

    @property
    def name(self) -> str:
        return self.metadata.get("name") or (self.path.stem if self.path else "policy")


def actor_state_to_network(
    actor_state: dict, obs_size: int, hidden_dims, activation: str
) -> PolicyNetwork:
    """A PolicyNetwork from an rsl_rl MLPModel state dict (keeps the normaliser when present)."""
    net = PolicyNetwork(obs_size, hidden_dims, activation)
    wanted = {k: v for k, v in actor_state.items() if k.startswith(("mlp.", "obs_normalizer."))}
    missing, unexpected = net.load_state_dict(wanted, strict=False)
    if [m for m in missing if not m.startswith("obs_normalizer.")] or unexpected:
        raise ValueError(
            f"actor state dict does not fit the network: missing {missing}, unexpected {unexpected}"
        )
    return net.eval()


def save_policy(path: str | Path, network: PolicyNetwork, metadata: dict) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    layout = ObservationLayout.from_dict(metadata["observation"])
    if layout.size != network.obs_size:
        raise ValueError(
            f"metadata observation size {layout.size} != network input {network.obs_size}"
        )
    blob = {
        "format": FORMAT,
        "version": VERSION,
        "network": {
            "hidden_dims": network.hidden_dims,
            "activation": network.activation,
            "obs_size": network.obs_size,
            "num_actions": network.num_actions,
            "norm_eps": network.norm_eps,
        },
        "state_dict": {k: v.detach().cpu().clone() for k, v in network.state_dict().items()},
        "metadata": metadata,
    }
    return atomic_write(path, lambda f: torch.save(blob, f))


def policy_search_dirs() -> list[Path]:
    """Where policies are looked up by name: the installed share dir, then the source tree."""
    dirs = []
    try:
        from ament_index_python.packages import get_package_share_directory

        dirs.append(Path(get_package_share_directory("quad_rl")) / "config" / "policies")
    except Exception:  # not installed / no ament index: fall back to the source tree
        pass
    dirs.append(Path(__file__).resolve().parents[1] / "config" / "policies")
    return dirs


def resolve_policy_path(name_or_path: str | Path, vehicle_name: str | None = None) -> Path:
    """A policy file path, or a shipped NAME looked up as <dir>/<vehicle>/<NAME>.pt (like the GC
    gain sets), then <dir>/<NAME>.pt. NAME may carry its vehicle: 'RL-Opt-Liss-FF_quadrotor'."""
    key = str(name_or_path)
    path = Path(key)
    if path.suffix == SUFFIX or path.parent != Path("."):
        if not path.is_file():
            raise FileNotFoundError(f"policy file '{path}' does not exist")
        return path
    candidates = []
    for d in policy_search_dirs():
        if vehicle_name:
            candidates.append(d / vehicle_name / f"{key}{SUFFIX}")
        for sub in sorted(p for p in d.iterdir() if p.is_dir()) if d.is_dir() else ():
            if key.endswith("_" + sub.name):
                candidates.append(sub / f"{key[: -len(sub.name) - 1]}{SUFFIX}")
        candidates.append(d / f"{key}{SUFFIX}")
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    raise FileNotFoundError(
        f"no policy named '{key}'"
        + (f" for vehicle '{vehicle_name}'" if vehicle_name else "")
        + f"; looked in: {', '.join(str(c) for c in candidates)}; shipped: {list_policies()}"
    )


def list_policies() -> list[str]:
    """Shipped policies as '<vehicle>/<NAME>'."""
    names = set()
    for d in policy_search_dirs():
        if d.is_dir():
            names |= {str(p.relative_to(d).with_suffix("")) for p in d.rglob(f"*{SUFFIX}")}
    return sorted(names)


def load_error_reason(exc: Exception) -> str:
    """One line on why torch.load(..., weights_only=True) failed, without torch's advice to
    load the file with weights_only=False (that would run whatever code the file holds)."""
    text = str(exc).strip()
    if "Weights only load failed" in text or "weights_only" in text:
        return (
            "it holds objects other than tensors and plain containers (refused: loading "
            "it could run code)"
        )
    return (text.splitlines() or [type(exc).__name__])[0]


def load_policy(name_or_path: str | Path, device="cpu", vehicle_name: str | None = None) -> Policy:
    """A shipped policy by NAME ('RL-Opt-Liss-FF' with vehicle_name, or
    'RL-Opt-Liss-FF_quadrotor') or a policy file path."""
    path = resolve_policy_path(name_or_path, vehicle_name)
    try:
        blob = torch.load(path, map_location=device, weights_only=True)
    except Exception as exc:  # torch raises RuntimeError, UnpicklingError, EOFError, ...
        raise ValueError(
            f"'{path}' is not a readable policy file (truncated, or not written by "
            f"quad_rl.policy.save_policy): {load_error_reason(exc)}"
        ) from None
    if not isinstance(blob, dict) or blob.get("format") != FORMAT:
        raise ValueError(f"'{path}' is not a quad_rl policy file (format tag missing)")
    if int(blob.get("version", 0)) > VERSION:
        raise ValueError(
            f"'{path}' has policy format version {blob['version']}; this code reads <= {VERSION}"
        )
    for key in ("network", "state_dict", "metadata"):
        if not isinstance(blob.get(key), dict):
            raise ValueError(f"'{path}': policy file lacks its '{key}' entry")
    spec = blob["network"]
    try:
        if int(spec["num_actions"]) != NUM_ACTIONS:
            raise ValueError(
                f"'{path}': the policy has {spec['num_actions']} actions; the action of this "
                f"project has {NUM_ACTIONS} (collective thrust + 3 body moments)"
            )
        net = PolicyNetwork(
            spec["obs_size"],
            spec["hidden_dims"],
            spec["activation"],
            spec["num_actions"],
            spec.get("norm_eps", 1e-2),
        )
    except (KeyError, TypeError) as exc:
        raise ValueError(
            f"'{path}': malformed 'network' entry ({type(exc).__name__}: {exc})"
        ) from None
    try:
        net.load_state_dict(blob["state_dict"])
    except RuntimeError as exc:
        detail = " ".join(str(exc).split())
        raise ValueError(
            f"'{path}': the weights do not fit the network {spec}: {detail[:300]}"
        ) from None
    for name, tensor in net.state_dict().items():
        if tensor.is_floating_point() and not bool(torch.isfinite(tensor).all()):
            raise ValueError(f"'{path}': non-finite values in the weights ('{name}')")
    net.to(device).eval()
    for p in net.parameters():
        p.requires_grad_(False)
    meta = blob["metadata"]
    if "observation" not in meta or "action" not in meta:
        raise ValueError(f"'{path}': policy metadata lacks 'observation' or 'action'")
    layout = ObservationLayout.from_dict(meta["observation"])
    if layout.size != net.obs_size:
        raise ValueError(
            f"'{path}': observation layout size {layout.size} != network input {net.obs_size}"
        )
    if not all(math.isfinite(float(v)) for v in meta["action"]["scale"]):
        raise ValueError(f"'{path}': non-finite action scaling")
    return Policy(net, meta, path)
