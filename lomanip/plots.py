"""Offline figures from saved logs (matplotlib, Agg backend: no window is ever opened)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from lomanip.config.scenario import load_scenario  # noqa: E402
from lomanip.config.schema import ConfigError  # noqa: E402
from lomanip.layouts import FEET, HANDS  # noqa: E402
from lomanip.logs import Log  # noqa: E402
from lomanip.outputs import replace_file  # noqa: E402

# what each figure reads
SUPPORT_CHANNELS = ("ref.contact_phase",) + tuple(f"ref.{foot}_foot_pose" for foot in FEET)
PLANNED_HAND_CHANNELS = tuple(f"ref.{hand}_hand_wrench" for hand in HANDS)
PLAN_CHANNELS = SUPPORT_CHANNELS + ("ref.zmp_ref", "ref.ext_zmp_ref", "pg.zmp", "pg.com") + PLANNED_HAND_CHANNELS
COMPARE_CHANNELS = SUPPORT_CHANNELS + ("ref.zmp_ref", "est.zmp", "est.com", "est.dcm", "pg.dcm")
RUN_CHANNELS = COMPARE_CHANNELS + ("ref.ext_zmp_ref", "pg.com", "pg.zmp", "est.hand_wrenches") + PLANNED_HAND_CHANNELS


def support_bounds(log: Log, prefix: str = "ref") -> tuple[np.ndarray, np.ndarray]:
    """Per-tick axis-aligned bounds (N, 2 axes, 2 = min/max) of the CoP regions of the feet in contact."""
    sole = log.meta.get("sole", {"half_length": 0.10, "half_width": 0.04})
    hl, hw = sole["half_length"], sole["half_width"]
    contact = log.block(prefix).contact_phase > 0.5
    feet = log.foot_poses(prefix)
    lo = np.full((log.time.size, 2), np.inf)
    hi = np.full((log.time.size, 2), -np.inf)
    for i in range(len(FEET)):
        pose = feet[:, i]
        c, s = np.cos(pose[:, 5]), np.sin(pose[:, 5])
        ext = np.stack([np.abs(c) * hl + np.abs(s) * hw, np.abs(s) * hl + np.abs(c) * hw], axis=1)
        m = contact[:, i][:, None]
        lo = np.where(m, np.minimum(lo, pose[:, :2] - ext), lo)
        hi = np.where(m, np.maximum(hi, pose[:, :2] + ext), hi)
    return lo, hi


def plot_plan(log: Log, path: str | Path, title: str = "") -> Path:
    """Reference ZMP, ext-ZMP reference, the PG's CoM and ZMP (x, y against time) with the support region, and the
    planned hand forces."""
    t, ref, pg = log.time, log.ref, log.pg
    lo, hi = support_bounds(log)
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for ax_i, axis in enumerate("xy"):
        ax = axes[ax_i]
        _support(ax, t, lo, hi, ax_i)
        ax.plot(t, ref.zmp_ref[:, ax_i], "k--", lw=1.0, label="reference ZMP")
        ax.plot(t, ref.ext_zmp_ref[:, ax_i], color="tab:orange", lw=1.0, label="reference ext-ZMP")
        ax.plot(t, pg.zmp[:, ax_i], color="tab:blue", lw=1.0, label="PG ZMP $z^d$")
        ax.plot(t, pg.com[:, ax_i], color="tab:red", lw=1.5, label="PG CoM $c^d$")
        ax.set_ylabel(f"{axis} [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="lower left", fontsize=8, ncol=5, framealpha=0.9)
    ax = axes[2]
    _, planned = log.planned_hand_wrenches()
    for h, (hand, ls) in enumerate(zip(HANDS, ("-", "--"))):
        f = planned[:, h]
        for j, (axis, col) in enumerate(zip("xyz", ("tab:red", "tab:green", "tab:blue"))):
            ax.plot(t, f[:, j], ls, color=col, lw=1.0, label=f"{hand} f_{axis}")
    ax.set_ylabel("planned hand force [N]")
    ax.set_xlabel("time [s]")
    ax.legend(loc="upper right", fontsize=8, ncol=3)
    ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    try:
        return replace_file(lambda p: fig.savefig(p, dpi=110), path)
    finally:
        plt.close(fig)


def _config_of(log: Log):
    config = log.meta.get("config")
    if config is not None and not isinstance(config, str):
        raise ConfigError("the log's meta.config is not YAML text")
    return load_scenario(data=config) if config is not None else None


def _support(ax, t, lo, hi, axis):
    ax.fill_between(t, lo[:, axis], hi[:, axis], color="0.88", step="mid", label="support region", lw=0)


def _gamma_split_panel(ax, t, log: Log, ylabel: str, ncol: int = 1) -> None:
    """gamma_bar^a in x and its split (17) into the CoM strategy's low and the ZMP strategy's high part."""
    st = log.st
    ax.plot(t, st.gamma_error[:, 0], "k", lw=1.0, label=r"$\bar\gamma^a_x$")
    ax.plot(t, st.gamma_error_low[:, 0], color="tab:red", label=r"$\bar\gamma^a_{L,x}$ (CoM strategy)")
    ax.plot(t, st.gamma_error_high[:, 0], color="tab:blue", label=r"$\bar\gamma^a_{H,x}$ (ZMP strategy)")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, ncol=ncol)
    ax.grid(alpha=0.3)


def _save(fig, path) -> Path:
    """Write the figure (whole or not at all) and close it."""
    try:
        fig.tight_layout()
        return replace_file(lambda p: fig.savefig(p, dpi=100), path)
    finally:
        plt.close(fig)


def plot_overview(log: Log, path, title: str = "") -> Path:
    """The panels of the paper's Figs. 7 and 9: hand forces (planned and measured); CoM, ZMP and ext-ZMP in x and y
    against time with the support region; the DCM error."""
    t, ref, est, pg = log.time, log.ref, log.est, log.pg
    lo, hi = support_bounds(log)
    fig, axes = plt.subplots(4, 1, figsize=(11, 12), sharex=True)
    ax = axes[0]
    _, _, measured = log.hand_wrenches()
    _, planned = log.planned_hand_wrenches()
    for h, hand in enumerate(HANDS):
        ls = "-" if h == 0 else "--"
        for j, (axis, col) in enumerate(zip("xyz", ("tab:red", "tab:green", "tab:blue"))):
            ax.plot(t, planned[:, h, j], ls, color=col, lw=0.8, alpha=0.5)
            ax.plot(t, measured[:, h, j], ls, color=col, lw=1.2, label=f"{hand} f_{axis}")
    ax.set_ylabel("hand force [N]\n(thin: planned)")
    ax.legend(loc="upper right", fontsize=7, ncol=3)
    for i, axis in enumerate("xy"):
        ax = axes[1 + i]
        _support(ax, t, lo, hi, i)
        ax.plot(t, ref.zmp_ref[:, i], "k--", lw=0.8, label="reference ZMP")
        ax.plot(t, ref.ext_zmp_ref[:, i], color="tab:orange", lw=0.9, label="reference ext-ZMP")
        ax.plot(t, est.zmp[:, i], color="tab:blue", lw=0.6, label="measured ZMP")
        ax.plot(t, pg.com[:, i], color="tab:pink", lw=1.0, label="planned CoM")
        ax.plot(t, est.com[:, i], color="tab:red", lw=1.2, label="measured CoM")
        ax.set_ylabel(f"{axis} [m]")
        ax.grid(alpha=0.3)
    axes[1].legend(loc="lower left", fontsize=7, ncol=3, framealpha=0.9)
    ax = axes[3]
    err = est.dcm - pg.dcm
    ax.plot(t, err[:, 0], label="DCM error x")
    ax.plot(t, err[:, 1], label="DCM error y")
    ax.set_ylabel("DCM error [m]")
    ax.set_xlabel("time [s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    return _save(fig, path)


def plot_gamma_split(log: Log, path, title: str = "") -> Path:
    """The panels of the paper's Fig. 10: hand force disturbance, gamma_bar with its low (CoM strategy) and high (ZMP
    strategy) parts, and the CoM / ZMP responses in x."""
    t, est, pg = log.time, log.est, log.pg
    fig, axes = plt.subplots(3, 1, figsize=(11, 9), sharex=True)
    _, _, measured = log.hand_wrenches()
    _, planned = log.planned_hand_wrenches()
    ax = axes[0]
    ax.plot(t, measured[:, :, 0].sum(axis=1), label="measured sum f_x")
    ax.plot(t, planned[:, :, 0].sum(axis=1), "k--", label="planned sum f_x")
    ax.set_ylabel("hand force [N]")
    ax.legend(fontsize=7)
    _gamma_split_panel(axes[1], t, log, "x [m]")
    ax = axes[2]
    ax.plot(t, pg.com[:, 0], color="tab:pink", label="planned CoM")
    ax.plot(t, est.com[:, 0], color="tab:red", label="measured CoM")
    ax.plot(t, pg.zmp[:, 0], "k--", lw=0.8, label="planned ZMP")
    ax.plot(t, est.zmp[:, 0], color="tab:blue", lw=0.6, label="measured ZMP")
    ax.set_ylabel("x [m]")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=9)
    return _save(fig, path)


def plot_object(log: Log, path, title: str = "", cfg=None) -> Path:
    """The manipulation panels (the paper's Figs. 11-13): the object's position and yaw against its plan (with the
    floor regions it is on), each hand's force on the robot in the object's frame (planned vs measured), gamma_bar
    and its split, and the CoM / ZMP / DCM errors against the PG."""
    t, est, pg = log.time, log.est, log.pg
    fig, axes = plt.subplots(4, 1, figsize=(11, 12), sharex=True)
    ax = axes[0]
    pose, plan = log.object.pose, log.ref.object_pose
    ax.plot(t, plan[:, 0], "k--", lw=0.8, label="planned x")
    ax.plot(t, plan[:, 1], "k:", lw=0.8, label="planned y")
    lo, hi = min(pose[:, :2].min(), plan[:, :2].min()) - 0.3, max(pose[:, :2].max(), plan[:, :2].max()) + 0.3
    for r in (cfg.floor.regions if cfg is not None else []):
        for edge in (r.center[0] - r.size[0] / 2, r.center[0] + r.size[0] / 2):
            if lo < edge < hi:
                ax.axhline(edge, color="0.7", lw=0.6)
        label_at = min(max(r.center[0], lo + 0.1), hi - 0.1)
        ax.text(t[0], label_at, f" region {r.name}: mu {r.friction:g}", fontsize=7, va="center", color="0.4")
    ax.set_ylim(lo, hi)
    ax.plot(t, pose[:, 0], color="tab:red", lw=1.2, label="object x")
    ax.plot(t, pose[:, 1], color="tab:green", lw=1.2, label="object y")
    ax.set_ylabel("object origin [m]\n(lines: region edges in x)")
    ax.grid(alpha=0.3)
    yaw_ax = ax.twinx()
    yaw_ax.plot(t, np.degrees(np.unwrap(plan[:, 5])), ":", color="tab:purple", lw=0.8, label="planned yaw")
    yaw_ax.plot(t, np.degrees(np.unwrap(pose[:, 5])), color="tab:purple", lw=1.0, label="yaw")
    yaw_ax.set_ylabel("yaw [deg]", color="tab:purple")
    lines = ax.get_legend_handles_labels()
    more = yaw_ax.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], loc="lower right", fontsize=7, ncol=3)
    ax = axes[1]
    # each hand's force on the robot in the object's planned frame: along its heading, across it, and vertical
    c, s = np.cos(plan[:, 5]), np.sin(plan[:, 5])
    _, _, measured = log.hand_wrenches()
    _, planned_forces = log.planned_hand_wrenches()
    for h, (hand, ls) in enumerate(zip(HANDS, ("-", "--"))):
        planned = planned_forces[:, h]
        for name, col, f in (("along", "tab:red", lambda w: c * w[:, 0] + s * w[:, 1]),
                             ("across", "tab:green", lambda w: -s * w[:, 0] + c * w[:, 1]),
                             ("vertical", "tab:blue", lambda w: w[:, 2])):
            ax.plot(t, f(planned), ls, color=col, lw=0.8, alpha=0.5)
            ax.plot(t, f(measured[:, h]), ls, color=col, lw=1.1, label=f"{hand} {name}")
    ax.set_ylabel("hand force on the robot [N]\n(object frame; thin: planned)")
    ax.legend(loc="lower left", fontsize=7, ncol=3)
    ax.grid(alpha=0.3)
    _gamma_split_panel(axes[2], t, log, "gamma error [m]", ncol=3)
    ax = axes[3]
    ax.plot(t, est.com[:, 0] - pg.com[:, 0], color="tab:red", label="CoM error x")
    ax.plot(t, est.zmp[:, 0] - pg.zmp[:, 0], color="tab:blue", lw=0.5, alpha=0.7, label="ZMP error x")
    ax.plot(t, est.dcm[:, 0] - pg.dcm[:, 0], color="k", lw=1.0, label="DCM error x")
    ax.set_ylabel("measured - PG [m]")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=7, ncol=3)
    ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=9)
    return _save(fig, path)


def plot_compare(logs: list[Log], labels: list[str], path, title: str = "") -> Path:
    """Overlay of runs (e.g. full method and an ablation): measured ZMP and CoM in x and y, DCM error."""
    fig, axes = plt.subplots(3, 1, figsize=(11, 9), sharex=True)
    lo, hi = support_bounds(logs[0])
    for i, axis in enumerate("xy"):
        _support(axes[i], logs[0].time, lo, hi, i)
        axes[i].plot(logs[0].time, logs[0].ref.zmp_ref[:, i], "k--", lw=0.8, label="reference ZMP")
    colors = [plt.cm.tab10(i % 10) for i in range(len(logs))]
    for log, label, col in zip(logs, labels, colors):
        for i in range(2):
            axes[i].plot(log.time, log.est.zmp[:, i], color=col, lw=0.5, alpha=0.8)
            axes[i].plot(log.time, log.est.com[:, i], color=col, lw=1.4, label=f"{label}: CoM (thick), ZMP")
        err = np.linalg.norm(log.est.dcm - log.pg.dcm, axis=1)
        axes[2].plot(log.time, err, color=col, label=label)
    for i, axis in enumerate("xy"):
        axes[i].set_ylabel(f"{axis} [m]")
        axes[i].grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="lower left")
    axes[2].set_ylabel("|DCM error| [m]")
    axes[2].set_xlabel("time [s]")
    axes[2].legend(fontsize=7)
    axes[2].grid(alpha=0.3)
    fig.suptitle(title, fontsize=9)
    return _save(fig, path)


def plot_run(run_dir) -> list[Path]:
    """Every figure a saved run (or plan) supports, written next to its log.npz; from the log alone."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ConfigError(f"{run_dir}: not a run directory" + (" (no such directory)" if not run_dir.exists() else ""))
    log = Log.load(run_dir)
    where = run_dir / "log.npz"
    title = log.meta.get("description", "")
    kind = log.meta.get("kind")
    if kind == "planner":
        log.require(PLAN_CHANNELS, "the plan figure", where)
        return [plot_plan(log, run_dir / "plan.png", title)]
    if kind != "closed_loop":
        raise ConfigError(f"{where}: a {kind or 'unknown'} log; lomanip plot draws closed-loop runs and plans")
    log.require(RUN_CHANNELS, "the run figures", where)
    if log.time.size == 0:
        raise ConfigError(f"{where}: holds no samples")
    try:
        cfg = _config_of(log)
    except ConfigError as e:
        raise ConfigError(f"{where}: its config: {e}") from e
    out = [plot_overview(log, run_dir / "overview.png", title)]
    if cfg is not None and cfg.analysis.disturbance_windows:
        log.require(("st.gamma_error", "st.gamma_error_low", "st.gamma_error_high"), "the gamma split figure", where)
        out.append(plot_gamma_split(log, run_dir / "gamma_split.png", title))
    if "object.pose" in log and "ref.object_pose" in log:
        out.append(plot_object(log, run_dir / "object.png", title, cfg))
    return out
