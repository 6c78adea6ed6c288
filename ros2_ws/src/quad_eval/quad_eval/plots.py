"""Figures of evaluation runs (matplotlib, Agg backend: no display needed)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def error_bands(history: np.ndarray) -> dict:
    """history (N, T, 2) of |position error| and |yaw error| (NaN after a failure) ->
    {'q25', 'median', 'q75'} each (T, 2), over the episodes still flying."""
    with np.errstate(all="ignore"):
        q = np.nanquantile(history, [0.25, 0.5, 0.75], axis=0)
    return {"q25": q[0], "median": q[1], "q75": q[2]}


def plot_error_over_time(history, control_dt: float, path: str | Path, title: str = "",
                         label: str | None = None) -> Path:
    """PNG of the position and yaw error over time: median with inter-quartile band."""
    history = np.asarray(history, dtype=np.float64)
    bands = error_bands(history)
    t = (np.arange(history.shape[1]) + 1) * control_dt
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for ax, k, ylabel in ((axes[0], 0, "position error (m)"), (axes[1], 1, "yaw error (rad)")):
        ax.fill_between(t, bands["q25"][:, k], bands["q75"][:, k], alpha=0.3, label="IQR")
        ax.plot(t, bands["median"][:, k], lw=1.5, label=label or "median")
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
