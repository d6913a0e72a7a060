"""Offline figures from saved logs (matplotlib, Agg backend: no window is ever opened)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from lomanip.logs import Log  # noqa: E402

FEET = ("left", "right")


def support_bounds(log: Log, prefix: str = "ref") -> tuple[np.ndarray, np.ndarray]:
    """Per-tick axis-aligned bounds (N, 2 axes, 2 = min/max) of the CoP regions of the feet in contact."""
    sole = log.meta.get("sole", {"half_length": 0.10, "half_width": 0.04})
    hl, hw = sole["half_length"], sole["half_width"]
    contact = log[f"{prefix}.contact_phase"] > 0.5
    lo = np.full((log.time.size, 2), np.inf)
    hi = np.full((log.time.size, 2), -np.inf)
    for i, foot in enumerate(FEET):
        pose = log[f"{prefix}.{foot}_foot_pose"]
        c, s = np.cos(pose[:, 5]), np.sin(pose[:, 5])
        ext = np.stack([np.abs(c) * hl + np.abs(s) * hw, np.abs(s) * hl + np.abs(c) * hw], axis=1)
        m = contact[:, i][:, None]
        lo = np.where(m, np.minimum(lo, pose[:, :2] - ext), lo)
        hi = np.where(m, np.maximum(hi, pose[:, :2] + ext), hi)
    return lo, hi


def plot_plan(log: Log, path: str | Path, title: str = "") -> Path:
    """Reference ZMP, ext-ZMP reference, the PG's CoM and ZMP (x, y against time) with the support region, and the
    planned hand forces."""
    t = log.time
    lo, hi = support_bounds(log)
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for ax_i, axis in enumerate("xy"):
        ax = axes[ax_i]
        ax.fill_between(t, lo[:, ax_i], hi[:, ax_i], color="0.85", step="mid", label="support region")
        ax.plot(t, log["ref.zmp_ref"][:, ax_i], "k--", lw=1.0, label="reference ZMP")
        ax.plot(t, log["ref.ext_zmp_ref"][:, ax_i], color="tab:orange", lw=1.0, label="reference ext-ZMP")
        ax.plot(t, log["pg.zmp"][:, ax_i], color="tab:blue", lw=1.0, label="PG ZMP $z^d$")
        ax.plot(t, log["pg.com"][:, ax_i], color="tab:red", lw=1.5, label="PG CoM $c^d$")
        ax.set_ylabel(f"{axis} [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="lower left", fontsize=8, ncol=5, framealpha=0.9)
    ax = axes[2]
    for hand, ls in (("left", "-"), ("right", "--")):
        f = log[f"ref.{hand}_hand_wrench"][:, 3:]
        for j, (axis, col) in enumerate(zip("xyz", ("tab:red", "tab:green", "tab:blue"))):
            ax.plot(t, f[:, j], ls, color=col, lw=1.0, label=f"{hand} f_{axis}")
    ax.set_ylabel("planned hand force [N]")
    ax.set_xlabel("time [s]")
    ax.legend(loc="upper right", fontsize=8, ncol=3)
    ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
