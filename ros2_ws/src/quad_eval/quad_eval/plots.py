"""Figures of evaluation runs (matplotlib, Agg backend: no display needed): the tracking error
over time of one or several controllers, drawn the same way for offline evaluations
(`evaluate`, the experiments) and for bags (`analyze`, `benchmark`)."""

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ERROR_TITLE = "tracking error over time: median and IQR over episodes"


def error_bands(history: np.ndarray) -> dict:
    """history (N, T, 2) of |position error| and |yaw error| (NaN after a failure) ->
    {'q25', 'median', 'q75'} each (T, 2), over the episodes still flying."""
    with np.errstate(all="ignore"):
        q = np.nanquantile(history, [0.25, 0.5, 0.75], axis=0)
    return {"q25": q[0], "median": q[1], "q75": q[2]}


def _as_array(history) -> np.ndarray:
    if hasattr(history, "detach"):  # a torch tensor, on any device
        history = history.detach().cpu().numpy()
    return np.asarray(history, dtype=np.float64)


def plot_error_over_time(
    histories: Mapping, control_dt: float, path: str | Path, title: str = ERROR_TITLE
) -> Path:
    """PNG of the position and yaw error over time, per controller: the median over episodes
    with its inter-quartile band (log scale).

    histories: controller label -> (N, T, 2) per-step |position error| (m) and |yaw error|
    (rad), NaN after a failure (EpisodeMetrics.error_history; numpy or torch). Step k is
    drawn at t = (k + 1) * control_dt (s), the time it was scored at."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, history in histories.items():
        history = _as_array(history)
        bands = error_bands(history)
        t = (np.arange(history.shape[1]) + 1) * control_dt
        for ax, k in zip(axes, (0, 1), strict=True):
            (line,) = ax.plot(t, bands["median"][:, k], lw=1.5, label=f"{label} (median)")
            ax.fill_between(
                t, bands["q25"][:, k], bands["q75"][:, k], alpha=0.25, color=line.get_color()
            )
    for ax, ylabel in zip(axes, ("position error (m)", "|yaw error| (rad)"), strict=True):
        ax.set_ylabel(ylabel)
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[1].set_xlabel("time (s)")
    if title:
        axes[0].set_title(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
