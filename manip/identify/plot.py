"""Figures of an identification, as PNG files (matplotlib's Agg backend, the style of
:mod:`manip.viewer.plot`, which sits above this layer): the excitation trajectory within its limits, and
the residuals of an estimate. Each function writes ``path`` (replacing a file there, as matplotlib's
``savefig`` does) and returns it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .._util.figures import pyplot, save_png
from .._util.types import PathLike
from .fit import Estimate
from .fourier import Excitation

_plt, _save = pyplot, save_png  # the module's names for the shared helpers (manip._util.figures)


def plot_excitation(excitation: Excitation, path: PathLike, points: int = 400) -> Path:
    """Position, velocity and acceleration of each joint over one period, with the limits the
    excitation keeps (dashed), and its condition number in the title."""
    plt = _plt()
    t = np.linspace(0.0, excitation.period, points)
    q, v, a = excitation(t)
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    limits = (
        (q, "position [rad or m]", excitation.lower, excitation.upper),
        (v, "velocity [rad/s or m/s]", -excitation.velocity, excitation.velocity),
        (a, "acceleration [rad/s² or m/s²]", -excitation.acceleration, excitation.acceleration),
    )
    for ax, (x, label, lo, hi) in zip(axes, limits):
        for j in range(x.shape[1]):
            line = ax.plot(t, x[:, j], label=f"joint {j + 1}")[0]
            for bound in (lo[j], hi[j]):
                if np.isfinite(bound):
                    ax.axhline(bound, color=line.get_color(), ls="--", lw=0.7)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncol=min(4, q.shape[1]))
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(
        f"Fourier excitation: {excitation.harmonics} harmonics, period {excitation.period:g} s, "
        f"condition number {excitation.condition:.3g} (dashed: limits)"
    )
    return _save(fig, path)


def plot_residuals(estimate: Estimate, path: PathLike) -> Path:
    """Each joint's residual (measured - identified torque) per sample, with its standard deviation."""
    plt = _plt()
    r = estimate.residuals
    n = r.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.6 * n + 1), sharex=True, squeeze=False)
    for j, ax in enumerate(axes[:, 0]):
        ax.plot(r[:, j], lw=0.6)
        s = estimate.sigma[j]
        ax.axhline(s, color="k", ls="--", lw=0.7)
        ax.axhline(-s, color="k", ls="--", lw=0.7)
        ax.set_ylabel(f"joint {j + 1}\n[N m or N]")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("sample")
    kind = ("weighted" if estimate.weighted else "ordinary") + (", consistent" if estimate.consistent else "")
    axes[0, 0].set_title(f"residual torques ({kind} least squares; dashed: +-1 std dev)")
    return _save(fig, path)
