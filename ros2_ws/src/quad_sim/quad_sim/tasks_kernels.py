"""The Warp maths of quad_sim.tasks (the launch plumbing lives there): the sinusoidal goals,
their derivatives and the reference window, generic in float32 / float64."""

import math
from typing import Any

import warp as wp

from quad_sim.kernel_maths import A1, A2, A3
from quad_sim.warp_core import instantiate

HALF_PI = math.pi / 2


@wp.func
def sinusoid(amplitude: Any, frequency: Any, phase: Any, t: Any, n: int):
    """n-th time derivative of A sin(w t + phi): A w^n sin(w t + phi + n pi/2)."""
    nf = type(t)(n)
    return amplitude * wp.pow(frequency, nf) * wp.sin(frequency * t + phase + nf * type(t)(HALF_PI))


@wp.kernel
def derivatives_kernel(
    amplitude: A2, frequency: A2, phase: A2, offset: A2, t: A1, order: int, out: A3
):
    """out (N, order + 1, 4): g and its derivatives at t[i] (m, rad, per s^n)."""
    i = wp.tid()
    for c in range(4):
        for n in range(order + 1):
            v = sinusoid(amplitude[i, c], frequency[i, c], phase[i, c], t[i], n)
            if n == 0:
                v = v + offset[i, c]
            out[i, n, c] = v


@wp.func
def write_window(
    amplitude: Any,
    frequency: Any,
    phase: Any,
    offset: Any,
    i: int,
    t: Any,
    horizon: int,
    dt: Any,
    goals: Any,
    rate: Any,
):
    """goals[i] (H + 1, 4) = g(t + k dt), k = 0..H; rate[i] (4,) = g'(t) of episode i.

    The phase advances by w dt per sample: (cos, sin) of the sample angle are rotated by
    (cos w dt, sin w dt) instead of evaluating H + 1 sines (exact up to rounding, ~1e-16
    relative per sample in float64)."""
    for c in range(4):
        a = amplitude[i, c]
        w = frequency[i, c]
        angle = w * t + phase[i, c]
        sn = wp.sin(angle)
        cs = wp.cos(angle)
        step_c = wp.cos(w * dt)
        step_s = wp.sin(w * dt)
        for k in range(horizon + 1):
            goals[i, k, c] = a * sn + offset[i, c]
            sn_next = sn * step_c + cs * step_s
            cs = cs * step_c - sn * step_s
            sn = sn_next
        rate[i, c] = sinusoid(a, w, phase[i, c], t, 1)


@wp.func
def goal_and_rate(amplitude: Any, frequency: Any, phase: Any, offset: Any, i: int, t: Any):
    """(g(t), g'(t)) of episode i as 4-vectors (x, y, z, yaw): write_window's point 0."""
    g = wp.vector(t, t, t, t)
    r = wp.vector(t, t, t, t)
    for c in range(4):
        a = amplitude[i, c]
        w = frequency[i, c]
        g[c] = a * wp.sin(w * t + phase[i, c]) + offset[i, c]
        r[c] = sinusoid(a, w, phase[i, c], t, 1)
    return g, r


@wp.kernel
def window_kernel(
    amplitude: A2,
    frequency: A2,
    phase: A2,
    offset: A2,
    t: A1,
    horizon: int,
    dt: Any,
    goals: A3,
    rate: A2,
):
    """The reference window of episode i at t[i] (write_window)."""
    i = wp.tid()
    write_window(amplitude, frequency, phase, offset, i, t[i], horizon, dt, goals, rate)


instantiate(derivatives_kernel, window_kernel)
