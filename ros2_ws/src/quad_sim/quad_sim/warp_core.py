"""Plumbing for the fused NVIDIA Warp kernels of the per-vehicle work (physics step, ...).

One kernel source serves the CPU (compiled to native code) and CUDA. Kernels are generic in the
scalar type (`typing.Any`) and instantiated for float32 and float64; they read and write torch
tensors in place through zero-copy views (no copies, no Warp arrays kept alive), so callers keep
seeing torch tensors.

* `init()` initialises Warp once, quietly. Compiled modules are cached on disk (by default in
  ~/.cache/warp); the first use of a module on a machine prints one line saying that it is
  compiling kernels once.
* `Kernel` launches one generic kernel on the dtype and device of its tensors, replaying a
  recorded launch so that a batch of one costs microseconds.
"""

import math
import os
import sys
import threading

import torch

_LOCK = threading.Lock()
_STATE = {"wp": None}
_WARNED = set()
_ALL_KERNELS = []

SCALARS = {torch.float32: "float32", torch.float64: "float64"}
"""Torch dtypes the kernels are instantiated for."""


def init():
    """The warp module, initialised once (quiet: no banner; no adjoint kernels — a process-wide
    Warp setting: these kernels are never differentiated)."""
    wp = _STATE["wp"]
    if wp is not None:
        return wp
    with _LOCK:
        if _STATE["wp"] is None:
            import warp

            warp.config.log_level = warp.LOG_WARNING      # no banner, no per-module log
            warp.config.enable_backward = False           # forward kernels only: half the build
            warp.init()
            _STATE["wp"] = warp
    return _STATE["wp"]


def warp_device(device: torch.device | str) -> str:
    """Warp device name of a torch device: 'cpu', 'cuda:N'."""
    device = torch.device(device)
    if device.type == "cpu":
        return "cpu"
    if device.type == "cuda":
        return f"cuda:{device.index if device.index is not None else torch.cuda.current_device()}"
    raise ValueError(f"Warp kernels run on 'cpu' or 'cuda', not '{device}'")


def as_dtype(t: torch.Tensor, dtype) -> torch.Tensor:
    """t in dtype (itself when it already is: cheaper than t.to on the batch-1 hot path)."""
    return t if t.dtype == dtype else t.to(dtype)


def _announce_compile(module, device: str) -> None:
    """Say once per process, before the first build, that kernels are being compiled (their
    binaries are not in the kernel cache yet: a fresh machine or a changed kernel)."""
    wp = init()
    if _WARNED:
        return
    try:
        from warp._src.context import _resolve_launch_block_dim

        block_dim = _resolve_launch_block_dim(wp.get_device(device), None)
        cached = os.path.isdir(os.path.join(wp.config.kernel_cache_dir,
                                            module.get_module_identifier(block_dim)))
    except Exception:  # pragma: no cover - cache layout is Warp-internal
        cached = True
    if not cached:
        _WARNED.add(module.name)
        print(f"quad_sim: compiling Warp kernels once for {device} (a few seconds per module; "
              f"cached in {wp.config.kernel_cache_dir})", file=sys.stderr, flush=True)


class Kernel:
    """A generic Warp kernel and its recorded launches, one per (scalar type, device).

    signature(wp, scalar) returns the concrete argument types of the kernel for a scalar type
    (wp.float32 or wp.float64); `launch(dim, args, dtype, device)` runs it with args given as
    torch tensors (passed as zero-copy descriptors, any strides) or Python scalars.

    group: the Kernel objects of one Python module (one Warp module). Every overload of the
    group is registered on the first use of any of them, so that the module's hash (its
    kernel-cache entry) does not depend on which kernel or dtype ran first."""

    def __init__(self, build, signature, group: list):
        self._build = build
        self._signature = signature
        self._overloads = None
        self._launches = {}
        self._group = group
        group.append(self)
        _ALL_KERNELS.append(self)

    def _register(self, wp):
        if self._overloads is None:
            kernel = self._build(wp)
            self._overloads = {}
            for torch_dtype, name in SCALARS.items():
                types = self._signature(wp, getattr(wp, name))
                self._overloads[torch_dtype] = (wp.overload(kernel, types), types)

    def _record(self, dtype, device: str):
        wp = init()
        for k in self._group:
            k._register(wp)
        if dtype not in SCALARS:
            raise TypeError(f"Warp kernels run in float32 or float64, not {dtype}")
        overload, types = self._overloads[dtype]
        _announce_compile(overload.module, device)
        params = [_default(wp, t) for t in types]
        cmd = wp.launch(overload, dim=1, inputs=params, device=device, record_cmd=True)
        return _Replay(cmd, [wp.types.is_array(t) for t in types])

    def launch(self, dim: int, args: list, dtype, device) -> None:
        """Run the kernel over dim threads; args in the kernel's order."""
        device = warp_device(device)
        key = (dtype, device)
        replay = self._launches.get(key)
        if replay is None:
            replay = self._launches[key] = self._record(dtype, device)
        if dim > 0:
            replay(dim, args)


class KernelModule:
    """The Warp functions and kernels of one Python module: `build(wp) -> {name: func or
    kernel}` runs once, on first use; `kernel(name, signature)` declares one of them as a
    launchable Kernel of the module's group (so its overloads are registered together)."""

    def __init__(self, build):
        self._build = build
        self._parts: dict = {}
        self.group: list = []

    def parts(self, wp) -> dict:
        if not self._parts:
            self._parts.update(self._build(wp))
        return self._parts

    def kernel(self, name: str, signature) -> Kernel:
        return Kernel(lambda wp: self.parts(wp)[name], signature, self.group)


PARALLEL_MIN = 1024
"""CPU launches over at least this many vehicles are split across cpu_threads() threads."""
_POOL = {}


def cpu_threads() -> int:
    """Threads for large CPU launches: QUAD_KERNEL_THREADS, else torch's intra-op threads."""
    value = os.environ.get("QUAD_KERNEL_THREADS")
    return max(1, int(value)) if value else torch.get_num_threads()


def _pool():
    """Worker threads for chunked CPU launches (the compiled call releases the GIL)."""
    threads = cpu_threads()
    if _POOL.get("threads") != threads:
        from concurrent.futures import ThreadPoolExecutor

        _POOL["executor"] = ThreadPoolExecutor(max_workers=max(1, threads - 1),
                                               thread_name_prefix="quad-kernels")
        _POOL["threads"] = threads
    return _POOL["executor"]


def warm_up(device="cpu") -> None:
    """Initialise Warp and load (compiling once, on a cold cache) the module of every kernel
    imported so far, in both dtypes: a node calls this while it starts, so that its first
    control step does not pay the ~1 s of Warp initialisation and module loading."""
    device = warp_device(device)
    for kernel in list(_ALL_KERNELS):
        for dtype in SCALARS:
            if (dtype, device) not in kernel._launches:
                kernel._launches[(dtype, device)] = kernel._record(dtype, device)


class _Replay:
    """A recorded launch whose arguments are updated in place.

    Array arguments are array_t descriptors mutated in place (data pointer, and shape / strides
    only when they change); scalars are re-packed only when their value changes. On the CPU the
    packed argument struct is kept too and the compiled kernel is called directly (what
    warp's Launch.launch does for a CPU launch, without rebuilding the struct per call); on
    CUDA the recorded launch is replayed (its parameter table points to the descriptors)."""

    def __init__(self, cmd, is_array):
        self.cmd = cmd
        self.is_array = is_array
        self.meta = [None] * len(is_array)
        self.dim = None
        self.struct = None
        self.lock = threading.Lock()
        if cmd.device.is_cpu and cmd.block_dim <= 1 and not cmd.adjoint:
            import ctypes

            fields = [(f"a{i}", type(p)) for i, p in enumerate(cmd.params[1:])]
            self.struct = type("Args", (ctypes.Structure,), {"_fields_": fields})()
            self.byref = ctypes.byref
            self.targets = [getattr(self.struct, f"a{i}") if is_array[i] else None
                            for i in range(len(is_array))]

    def __call__(self, dim: int, args: list) -> None:
        with self.lock:     # the descriptors are shared: one launch of this kernel at a time
            self._launch(dim, args)

    def _launch(self, dim: int, args: list) -> None:
        cmd, meta, struct = self.cmd, self.meta, self.struct
        for i, a in enumerate(args):
            if self.is_array[i]:
                c = self.targets[i] if struct is not None else cmd.params[i + 1]
                layout = (a.shape, a.stride())
                if meta[i] != layout:
                    size = a.element_size()
                    c.ndim = a.dim()
                    for d in range(a.dim()):
                        c.shape[d] = a.shape[d]
                        c.strides[d] = a.stride(d) * size
                    meta[i] = layout
                c.data = a.data_ptr()
            elif meta[i] is None or meta[i][0] != a:
                cmd.set_param_at_index(i, a)
                if struct is not None:
                    setattr(struct, f"a{i}", cmd.params[i + 1])
                meta[i] = (a,)
        if dim != self.dim:
            cmd.set_dim(dim)
            self.dim = dim
        if cmd.device.is_cuda:   # on torch's current stream, ordered with the torch ops
            cmd.launch(stream=_STATE["wp"].stream_from_torch(
                torch.cuda.current_stream(cmd.device.ordinal)))
        elif struct is None:
            cmd.launch()
        elif dim >= PARALLEL_MIN and cpu_threads() > 1:
            self._parallel(dim, args)
        else:
            cmd.hooks.forward(self.byref(cmd.bounds), self.byref(struct))

    def _parallel(self, dim: int, args: list) -> None:
        """Run the CPU kernel on contiguous chunks of the vehicles in cpu_threads() threads:
        every array whose leading dimension is the launch dimension (per-vehicle data) is
        offset to the chunk; the others (shared constants) are passed as they are. Vehicles are
        independent, so the result equals one launch."""
        import ctypes

        from warp._src.context import _build_launch_bounds_from_tuple

        threads = cpu_threads()
        edges = [dim * k // threads for k in range(threads + 1)]
        calls = []
        for start, stop in zip(edges[:-1], edges[1:], strict=True):
            chunk = type(self.struct).from_buffer_copy(self.struct)
            for i, a in enumerate(args):
                if self.is_array[i] and a.dim() > 0 and a.shape[0] == dim:
                    c = getattr(chunk, f"a{i}")
                    c.data = a.data_ptr() + start * a.stride(0) * a.element_size()
                    c.shape[0] = stop - start
            bounds = _build_launch_bounds_from_tuple((stop - start,),
                                                     self.cmd.kernel.adj.kernel_dim)
            calls.append((bounds, chunk))
        forward = self.cmd.hooks.forward
        futures = [_pool().submit(forward, ctypes.byref(b), ctypes.byref(c))
                   for b, c in calls[1:]]
        forward(ctypes.byref(calls[0][0]), ctypes.byref(calls[0][1]))
        for f in futures:
            f.result()


def _default(wp, t):
    """A placeholder value of argument type t, to record a launch."""
    if wp.types.is_array(t):
        return None
    return t(0)


_FUNCS = {}
PI = math.pi
TWO_PI = 2.0 * math.pi
"""Module constants, read by the kernels in the precision of their scalar type (a Python float
expression inside a kernel would be evaluated in float32)."""


def funcs(wp) -> dict:
    """Warp functions shared by the kernels of several packages (one home per formula)."""
    if _FUNCS:
        return _FUNCS
    from typing import Any

    @wp.func
    def wrap(a: Any):
        """Angle wrapped to [-pi, pi) rad, as torch.remainder(a + pi, 2 pi) - pi."""
        two_pi = type(a)(TWO_PI)
        m = wp.mod(a + type(a)(PI), two_pi)
        if m < type(a)(0.0):
            m = m + two_pi
        return m - type(a)(PI)

    @wp.func
    def yaw_rotate(yaw: Any, r: Any):
        """Rz(yaw) r (world rotation about z of a 3-vector)."""
        c = wp.cos(yaw)
        s = wp.sin(yaw)
        return wp.vector(c * r[0] - s * r[1], s * r[0] + c * r[1], r[2])

    @wp.func
    def vec3_at(a: Any, i: int):
        """Row i of an (N, 3) array as a vector."""
        return wp.vector(a[i, 0], a[i, 1], a[i, 2])

    @wp.func
    def vec4_at(a: Any, i: int):
        """Row i of an (N, 4) array as a vector."""
        return wp.vector(a[i, 0], a[i, 1], a[i, 2], a[i, 3])

    @wp.func
    def mat3_at(a: Any, i: int):
        """Entry i of an (N, 3, 3) array as a matrix."""
        return wp.matrix_from_rows(wp.vector(a[i, 0, 0], a[i, 0, 1], a[i, 0, 2]),
                                   wp.vector(a[i, 1, 0], a[i, 1, 1], a[i, 1, 2]),
                                   wp.vector(a[i, 2, 0], a[i, 2, 1], a[i, 2, 2]))

    @wp.func
    def com_goal(goals: Any, i: int, k: int, convert: int, r: Any):
        """Goal position k of vehicle i (m, world); with convert, that of the COM under a level
        vehicle at the goal yaw holding its end-effector (body offset r) on the goal:
        p_com = p_ee - Rz(psi_d) r (the EE -> COM reference conversion of GC and RL)."""
        p = wp.vector(goals[i, k, 0], goals[i, k, 1], goals[i, k, 2])
        if convert != 0:
            p = p - yaw_rotate(goals[i, k, 3], r)
        return p

    @wp.func
    def com_goal_velocity(goals: Any, rate: Any, i: int, convert: int, r: Any):
        """v_d of vehicle i (m/s, world); with convert, the COM's:
        v_com = v_ee - psi_d' z_W x (Rz(psi_d) r) (the time derivative of com_goal)."""
        v = wp.vector(rate[i, 0], rate[i, 1], rate[i, 2])
        if convert != 0:
            arm = yaw_rotate(goals[i, 0, 3], r)
            v = v - wp.vector(-rate[i, 3] * arm[1], rate[i, 3] * arm[0], type(arm[0])(0.0))
        return v

    _FUNCS.update(wrap=wrap, yaw_rotate=yaw_rotate, vec3_at=vec3_at, vec4_at=vec4_at,
                  mat3_at=mat3_at, com_goal=com_goal, com_goal_velocity=com_goal_velocity)
    return _FUNCS


def array_type(wp, scalar, ndim: int):
    """wp.array of `scalar` with ndim dimensions."""
    return wp.array(dtype=scalar, ndim=ndim)


_ROTATION = {}


def rotation_funcs(wp) -> dict:
    """quat_to_matrix as a Warp function (the formula of quad_sim.rotation.quat_to_matrix)."""
    if _ROTATION:
        return _ROTATION
    from typing import Any

    @wp.func
    def quat_to_matrix(q: Any):
        """R_wb of a unit quaternion q = (x, y, z, w)."""
        one = type(q[0])(1.0)
        two = type(q[0])(2.0)
        x = q[0]
        y = q[1]
        z = q[2]
        w = q[3]
        xx = x * x
        yy = y * y
        zz = z * z
        return wp.matrix_from_rows(
            wp.vector(one - two * (yy + zz), two * (x * y - w * z), two * (x * z + w * y)),
            wp.vector(two * (x * y + w * z), one - two * (xx + zz), two * (y * z - w * x)),
            wp.vector(two * (x * z - w * y), two * (y * z + w * x), one - two * (xx + yy)))

    _ROTATION.update(quat_to_matrix=quat_to_matrix)
    return _ROTATION
