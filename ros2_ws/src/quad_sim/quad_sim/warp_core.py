"""Launch plumbing for the fused NVIDIA Warp kernels of the per-vehicle work (physics step, ...).

One kernel source serves the CPU (compiled to native code) and CUDA. The kernels are declared at
module level in the *_kernels modules (quad_sim.kernel_maths holds the shared Warp functions),
generic in the scalar type (`typing.Any`) and instantiated there for float32 and float64
(`instantiate`); they read and write torch tensors in place through zero-copy views (no copies,
no Warp arrays kept alive), so callers keep seeing torch tensors.

* `init()` initialises Warp once, quietly. Compiled modules are cached on disk (by default in
  ~/.cache/warp); the first use of a module on a machine prints one line saying that it is
  compiling kernels once.
* `Kernel` launches one generic kernel with named arguments on the dtype and device of its
  tensors, replaying a recorded launch so that a batch of one costs microseconds. It imports
  its kernels module on the first launch, so importing the packages does not load Warp.
* `warp_internals()`: the private Warp functions used here, behind one version check.
* `count_launches()`: launches and their time (profiling).
"""

import os
import sys
import threading
import time
from typing import Any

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

            warp.config.log_level = warp.LOG_WARNING  # no banner, no per-module log
            warp.config.enable_backward = False  # forward kernels only: half the build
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


WARP_VERSIONS = ((1, 19), (1, 20))
"""Warp releases (major, minor) whose private launch internals `warp_internals` knows."""


def warp_internals():
    """The two private Warp functions this module uses, behind one version check:
    (resolve_launch_block_dim(device, block_dim), build_launch_bounds(shape, kernel_dim)).
    A Warp release outside WARP_VERSIONS raises a clear error instead of failing later."""
    wp = init()
    version = tuple(int(x) for x in wp.__version__.split(".")[:2])
    if version not in WARP_VERSIONS:
        raise RuntimeError(
            f"quad_sim.warp_core knows Warp {WARP_VERSIONS}, not "
            f"{wp.__version__}: check warp_internals() and pin warp-lang"
        )
    from warp._src.context import _build_launch_bounds_from_tuple, _resolve_launch_block_dim

    return _resolve_launch_block_dim, _build_launch_bounds_from_tuple


def _announce_compile(module, device: str) -> None:
    """Say once per process, before the first build, that kernels are being compiled (their
    binaries are not in the kernel cache yet: a fresh machine or a changed kernel)."""
    wp = init()
    if _WARNED:
        return
    resolve_block_dim, _ = warp_internals()
    block_dim = resolve_block_dim(wp.get_device(device), None)
    cached = os.path.isdir(
        os.path.join(wp.config.kernel_cache_dir, module.get_module_identifier(block_dim))
    )
    if not cached:
        _WARNED.add(module.name)
        print(
            f"quad_sim: compiling Warp kernels once for {device} (a few seconds per module; "
            f"cached in {wp.config.kernel_cache_dir})",
            file=sys.stderr,
            flush=True,
        )


def overload_types(wp, kernel, scalar) -> list:
    """The concrete argument types of a generic kernel for one scalar type: an array of
    dtype Any becomes an array of `scalar` (same ndim), an Any scalar becomes `scalar`,
    concrete types (int, bool arrays) stay."""
    types = []
    for arg in kernel.adj.args:
        t = arg.type
        if wp.types.is_array(t) and t.dtype is Any:
            t = wp.array(dtype=scalar, ndim=t.ndim)
        elif t is Any:
            t = scalar
        types.append(t)
    return types


def instantiate(*kernels) -> None:
    """Register the float32 and float64 overloads of module-level generic kernels (a kernels
    module calls this once at import, for all of its kernels, so that its Warp module's hash —
    its kernel-cache entry — never depends on which kernel or dtype ran first)."""
    wp = init()
    for kernel in kernels:
        _OVERLOADS[kernel] = {
            torch_dtype: (
                wp.overload(kernel, overload_types(wp, kernel, getattr(wp, name))),
                overload_types(wp, kernel, getattr(wp, name)),
            )
            for torch_dtype, name in SCALARS.items()
        }


_OVERLOADS: dict = {}


class Kernel:
    """Launches of one module-level generic Warp kernel, one recorded launch per (scalar
    type, device).

    load() returns the kernel (it imports the kernels module, so Warp loads on the first
    launch, not at import). `launch(dim, dtype, device, **args)` runs it with every argument
    named as in the kernel's signature: torch tensors (zero-copy descriptors, any strides) or
    Python scalars."""

    def __init__(self, load):
        self._load = load
        self._kernel = None
        self._names = None
        self._launches = {}
        self._by_device = {}
        """(dtype, the device as the caller gave it) -> replay: skips parsing the device."""
        _ALL_KERNELS.append(self)

    @property
    def kernel(self):
        if self._kernel is None:
            kernel = self._load()
            if kernel not in _OVERLOADS:
                raise RuntimeError(
                    f"kernel {kernel.key} has no overloads: its module must "
                    "call warp_core.instantiate(...)"
                )
            self._names = [a.label for a in kernel.adj.args]
            self._kernel = kernel
        return self._kernel

    @property
    def name(self) -> str:
        return self.kernel.key

    def _record(self, dtype, device: str):
        wp = init()
        if dtype not in SCALARS:
            raise TypeError(f"Warp kernels run in float32 or float64, not {dtype}")
        overload, types = _OVERLOADS[self.kernel][dtype]
        _announce_compile(overload.module, device)
        params = [_default(wp, t) for t in types]
        cmd = wp.launch(overload, dim=1, inputs=params, device=device, record_cmd=True)
        return _Replay(cmd, [wp.types.is_array(t) for t in types])

    def launch(self, dim: int, dtype, device, **args) -> None:
        """Run the kernel over dim threads with its arguments by name."""
        replay = self._by_device.get((dtype, device))
        if replay is None:
            name = warp_device(device)
            replay = self._launches.get((dtype, name))
            if replay is None:
                replay = self._launches[(dtype, name)] = self._record(dtype, name)
            self._by_device[(dtype, device)] = replay
        try:
            ordered = [args[name] for name in self._names]
        except KeyError as missing:
            raise TypeError(f"kernel {self.name} needs argument {missing}") from None
        if len(args) != len(ordered):
            extra = sorted(set(args) - set(self._names))
            raise TypeError(f"kernel {self.name} has no argument(s) {extra}")
        if dim > 0:
            if _COUNTING:
                start = time.perf_counter()
                replay(dim, ordered)
                _count(self, dim, time.perf_counter() - start)
            else:
                replay(dim, ordered)


_COUNTING = []
"""The open `count_launches` records (profiling only; empty: no timing on the hot path)."""


def _count(kernel, dim: int, seconds: float) -> None:
    for record in _COUNTING:
        entry = record.setdefault(kernel.name, {"launches": 0, "threads": 0, "seconds": 0.0})
        entry["launches"] += 1
        entry["threads"] += dim
        entry["seconds"] += seconds


class count_launches:  # noqa: N801 - used as a context manager, like a function
    """Count the kernel launches made inside `with count_launches() as record:`: record is
    {kernel name: {'launches', 'threads' (summed dim), 'seconds' (wall time inside launch)}}
    (bench/ profiling; adds a timer per launch while open)."""

    def __enter__(self) -> dict:
        self.record = {}
        _COUNTING.append(self.record)
        return self.record

    def __exit__(self, *exc) -> None:
        _COUNTING.remove(self.record)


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

        _POOL["executor"] = ThreadPoolExecutor(
            max_workers=max(1, threads - 1), thread_name_prefix="quad-kernels"
        )
        _POOL["threads"] = threads
    return _POOL["executor"]


def warm_up(device="cpu", dtypes=tuple(SCALARS)) -> None:
    """Initialise Warp and load (compiling once, on a cold cache) the module of every kernel
    imported so far, in `dtypes` (default both): a node calls this while it starts, so that
    its first control step does not pay the ~1 s of Warp initialisation and module loading."""
    device = warp_device(device)
    for kernel in list(_ALL_KERNELS):
        for dtype in dtypes:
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
        self.last = [None] * len(is_array)
        """The tensors of the last launch, held so that an unchanged one (same object, so the
        same storage: nothing here resizes or re-points a tensor) is not re-described."""
        self.dim = None
        self.struct = None
        self.lock = threading.Lock()
        if cmd.device.is_cpu and cmd.block_dim <= 1 and not cmd.adjoint:
            import ctypes

            fields = [(f"a{i}", type(p)) for i, p in enumerate(cmd.params[1:])]
            self.struct = type("Args", (ctypes.Structure,), {"_fields_": fields})()
            self.byref = ctypes.byref
            self.targets = [
                getattr(self.struct, f"a{i}") if is_array[i] else None for i in range(len(is_array))
            ]

    def __call__(self, dim: int, args: list) -> None:
        with self.lock:  # the descriptors are shared: one launch of this kernel at a time
            self._launch(dim, args)

    def _launch(self, dim: int, args: list) -> None:
        cmd, meta, struct, last = self.cmd, self.meta, self.struct, self.last
        for i, a in enumerate(args):
            if self.is_array[i]:
                if a is last[i]:  # the same tensor as last launch (a constant): unchanged
                    continue
                last[i] = a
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
        if cmd.device.is_cuda:  # on torch's current stream, ordered with the torch ops
            cmd.launch(
                stream=_STATE["wp"].stream_from_torch(torch.cuda.current_stream(cmd.device.ordinal))
            )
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

        _, build_launch_bounds = warp_internals()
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
            bounds = build_launch_bounds((stop - start,), self.cmd.kernel.adj.kernel_dim)
            calls.append((bounds, chunk))
        forward = self.cmd.hooks.forward
        futures = [_pool().submit(forward, ctypes.byref(b), ctypes.byref(c)) for b, c in calls[1:]]
        forward(ctypes.byref(calls[0][0]), ctypes.byref(calls[0][1]))
        for f in futures:
            f.result()


def _default(wp, t):
    """A placeholder value of argument type t, to record a launch."""
    if wp.types.is_array(t):
        return None
    return t(0)
