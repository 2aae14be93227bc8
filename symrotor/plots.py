"""Matplotlib figures (Agg backend, PNG): Campbell diagrams, mode shapes, time responses."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def campbell_figure(result, title: str = "Campbell diagram"):
    fig, ax = plt.subplots(figsize=(7, 5))
    styles = {"forward": "-", "backward": "--", "torsional": ":", "mixed": "-."}
    for j in range(result.frequencies.shape[1]):
        w = result.whirl[len(result.whirl) // 2][j]
        ax.plot(result.speeds, result.frequencies[:, j], styles.get(w, "-"), label=f"mode {j + 1} ({w})")
    ax.plot(result.speeds, result.speeds, "k-", lw=0.8, label="1x")
    for c in result.critical:
        ax.plot(c["speed"], c["speed"], "ro", ms=5)
        ax.annotate(f"{c['speed']:.0f}", (c["speed"], c["speed"]), textcoords="offset points", xytext=(4, -10), fontsize=7)
    ax.set_xlabel("spin speed [rad/s]")
    ax.set_ylabel("damped natural frequency [rad/s]")
    ax.set_ylim(0, max(result.frequencies.max(), result.speeds.max()) * 1.05)
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    return fig


def mode_shapes_figure(nodes: np.ndarray, modes: list, n: int = 6, title: str = "Mode shapes"):
    """Real parts of v and w along the rotor, each mode normalized to unit maximum."""
    fig, axes = plt.subplots(min(n, len(modes)), 1, figsize=(7, 1.8 * min(n, len(modes))), sharex=True, squeeze=False)
    for ax, m in zip(axes[:, 0], modes[:n], strict=False):
        s = m.shape.reshape(-1, 5)
        k = np.argmax(np.abs(s[:, :2]).max(axis=1))
        ref = s[k, 0] if abs(s[k, 0]) >= abs(s[k, 1]) else s[k, 1]
        if m.whirl == "torsional":
            ref = s[np.argmax(np.abs(s[:, 4])), 4]
        s = s / (ref if ref != 0 else 1)
        if m.whirl == "torsional":
            ax.plot(nodes, s[:, 4].real, "g-o", ms=2, label="phi")
        else:
            ax.plot(nodes, s[:, 0].real, "b-o", ms=2, label="v")
            ax.plot(nodes, s[:, 1].real, "r-o", ms=2, label="w")
        ax.set_ylabel(f"{m.frequency:.0f} rad/s\n{m.whirl}", fontsize=7)
        ax.axhline(0, color="k", lw=0.5)
        ax.legend(fontsize=6, loc="upper right")
    axes[-1, 0].set_xlabel("x [m]")
    fig.suptitle(title)
    return fig


def response_figure(t: np.ndarray, series: dict[str, np.ndarray], title: str, ylabel: str = "displacement",
                    overlay: dict[str, np.ndarray] | None = None):  # fmt: skip
    """Time histories; `overlay` (e.g. the reduced model) drawn dotted over `series`."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, y in series.items():
        ax.plot(t, y, lw=1.2, label=name)
    for name, y in (overlay or {}).items():
        ax.plot(t, y, ":", lw=1.8, label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return fig
