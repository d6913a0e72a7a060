"""Metrics of a closed-loop run, computed from its log alone (so they can be recomputed from a saved log.npz)."""

from __future__ import annotations

import math
import re

import numpy as np

from lomanip.config.plan import T_MAX, X_MAX
from lomanip.logs import Log
from lomanip.geometry import footprint, point_in_convex_hull
from lomanip.layouts import FEET, HANDS, unpack_hand_wrenches
from lomanip.spatial import rotation_rpy

# What a simulated humanoid's state can be. Beyond these, the simulation blew up ("diverged"): it is not a fall.
POSITION_MAX = X_MAX  # m: a body's coordinate beyond the largest one a scenario may name
# m/s or rad/s, any generalized velocity: 2.7 x the fastest joint velocity limit in the shipped robots' URDFs (37,
# 15 and 7 rad/s), 10 x what a body reaches falling 50 m; a rolling object's wheel or flange turns
# far slower
VELOCITY_MAX = 100.0
# a foot's or hand's F/T force beyond 100 x the robot's weight (a hard landing reads about 10 x)
FORCE_MAX_WEIGHTS = 100.0
# what a metric of a run can be (its unit read from its name, ``METRIC_UNITS``): errors, drifts and slips of a
# humanoid's run are metres, not tens of metres; an angle is within a turn; a ratio of two sane quantities beyond
# 1000 has a denominator at the noise level
METRIC_DISTANCE_MAX = 100.0  # m
METRIC_ANGLE_MAX = 360.0  # deg
METRIC_RATIO_MAX = 1.0e3
# (pattern on a metric's name, its unit), the first match counts; a name that matches none takes its parent's (a
# window's name under ``com_sway_y_amp``), and a metric with no unit the loosest bound (forces)
METRIC_UNITS = (
    (r"(_ratio|_share|_rel_error|_factor|overshoot|_per_.*|friction|kappa.*)$", "ratio"),
    (r"_deg$", "deg"),
    (r"^wall_time$", "wall"),  # the computer's time, not the run's: no physical bound
    (r"(^|_)(time|start|end|duration|period)$", "s"),
    (r"(force|push|_part)", "N"),
    (r"(_m|_rms|_dev|_amp|_x|_y|_error|_st|_pg|gamma_bar.*)$", "m"),
)


def metric_bounds(weight: float) -> dict[str, float]:
    """unit of ``METRIC_UNITS`` -> the largest magnitude a metric in it can have, for a robot of ``weight`` [N]."""
    return {"ratio": METRIC_RATIO_MAX, "deg": METRIC_ANGLE_MAX, "wall": math.inf, "s": T_MAX,
            "N": FORCE_MAX_WEIGHTS * weight, "m": METRIC_DISTANCE_MAX}


def metric_unit(name: str, inherited: str | None = None) -> str:
    """The unit of the metric ``name`` (``METRIC_UNITS``): its own, else ``inherited`` (its parent's), else 'N'."""
    for pattern, unit in METRIC_UNITS:
        if re.search(pattern, name):
            return unit
    return inherited or "N"


def plausible_metrics(metrics: dict, weight: float, _unit: str | None = None) -> dict:
    """``metrics`` (nested windows too) with every number no run can measure as None: a non-finite one, or one beyond
    its unit's bound (``metric_bounds``, the unit read from its name: ``metric_unit``). ``weight``: the robot's [N]."""
    bounds, out = metric_bounds(weight), {}
    for name, value in metrics.items():
        unit = metric_unit(str(name), _unit)
        if isinstance(value, dict):
            out[name] = plausible_metrics(value, weight, unit)
        elif isinstance(value, (float, int, np.floating, np.integer)) and not isinstance(value, (bool, np.bool_)):
            out[name] = float(value) if math.isfinite(value) and abs(value) <= bounds[unit] else None
        else:
            out[name] = value
    return out


def first_implausible_row(log: Log, weight: float) -> tuple[int, str] | None:
    """The first row of ``log`` holding a value no simulated humanoid reaches, and what it is: a non-finite value in
    any channel, a coordinate of the base, the CoM or the object beyond POSITION_MAX, a foot's normal force or a
    hand's force beyond FORCE_MAX_WEIGHTS x ``weight`` [N]; None when every row is plausible (or there is none)."""
    if log.time.size == 0:  # stopped before its first tick (a Ctrl-C as the run starts)
        return None
    checks = [(f"{name} not finite", ~np.isfinite(values).all(axis=1)) for name, values in log.channels.items()]
    for name, columns in (("est.base_pose", slice(0, 3)), ("est.com", slice(0, 3)), ("object.pose", slice(0, 3))):
        if name in log:
            checks.append((f"{name} beyond {POSITION_MAX:g} m", np.abs(log[name][:, columns]).max(axis=1) > POSITION_MAX))
    force_max = FORCE_MAX_WEIGHTS * weight
    if "est.foot_forces" in log:
        checks.append((f"est.foot_forces beyond {FORCE_MAX_WEIGHTS:g} x the robot's weight ({force_max:.0f} N)",
                       np.abs(log["est.foot_forces"]).max(axis=1, initial=0.0) > force_max))
    if "est.hand_wrenches" in log:
        forces = np.linalg.norm(unpack_hand_wrenches(log["est.hand_wrenches"])[2], axis=2)
        checks.append((f"a hand force (est.hand_wrenches) beyond {FORCE_MAX_WEIGHTS:g} x the robot's weight "
                       f"({force_max:.0f} N)", forces.max(axis=1, initial=0.0) > force_max))
    first = [(int(np.argmax(bad)), what) for what, bad in checks if bad.any()]
    if not first:
        return None
    row, what = min(first, key=lambda f: f[0])
    return row, f"{what} at t = {log.time[row]:.3f} s"


def tilt_deg(rpy: np.ndarray) -> np.ndarray:
    """Angle between the body z axis and the world z axis, for rows of (roll, pitch, yaw)."""
    return np.degrees(np.arccos(np.clip(np.cos(rpy[:, 0]) * np.cos(rpy[:, 1]), -1.0, 1.0)))


def rms(x: np.ndarray) -> float:
    x = np.asarray(x)
    if x.size == 0:
        return float("nan")
    return float(np.sqrt(np.mean(np.sum(x.reshape(x.shape[0], -1) ** 2, axis=1))))


def zmp_in_support_ratio(log: Log, points: np.ndarray, mask: np.ndarray | None = None,
                         include_loaded: bool = True, loaded: float = 50.0) -> float:
    """Share of ticks where the measured ZMP is inside the support polygon: the hull of the sole footprints (contact
    points) at their planned poses of the feet the plan has in contact, and, with ``include_loaded``, of the feet that
    measurably carry load (> ``loaded`` N: a foot whose lift-off lags the plan by a few ms is still support)."""
    contact = log.ref.contact_phase > 0.5
    if include_loaded:
        contact = contact | (log.est.foot_forces > loaded)
    zmp, feet = log.est.zmp, log.foot_poses()
    idx = np.arange(log.time.size) if mask is None else np.flatnonzero(mask)
    inside = 0
    for k in idx:
        corners = [footprint(feet[k, i], points) for i in range(len(FEET)) if contact[k, i]]
        inside += point_in_convex_hull(zmp[k], np.concatenate(corners), tol=1e-9)
    return inside / max(idx.size, 1)


def torque_peaks(log: Log, start: float = -math.inf, end: float = math.inf) -> dict[str, tuple[float, float]]:
    """joint -> (largest |torque| the plant applied at the logged ticks from ``start`` to ``end`` [N m], its effort
    limit), for every actuator; {} for a log without ``plant.actuation``."""
    act = log.meta.get("actuators")
    if act is None or "plant.actuation" not in log:
        return {}
    window = (log.time >= start) & (log.time <= end)
    tau = log.plant.actuation[window]
    peaks = np.abs(tau).max(axis=0) if tau.shape[0] else np.zeros(len(act["joints"]))
    return {j: (float(p), float(lim)) for j, p, lim in zip(act["joints"], peaks, act["effort_limits"])}


def foot_slip(log: Log, min_force: float = 50.0) -> float:
    """Largest horizontal drift of a foot during a stance (planned in contact and loaded) from where it was at the
    stance's start [m]."""
    contact = log.ref.contact_phase > 0.5
    forces = log.est.foot_forces
    soles = log.sole_poses()
    worst = 0.0
    for i in range(len(FEET)):
        stance = contact[:, i] & (forces[:, i] > min_force)
        xy = soles[:, i, :2]
        start = None
        for k in range(stance.size):
            if stance[k]:
                if start is None:
                    start = xy[k]
                worst = max(worst, float(np.linalg.norm(xy[k] - start)))
            else:
                start = None
    return worst


def run_outcome(info: dict) -> dict:
    """How a run ended, from ``ClosedLoop.simulate``'s info: fell (fall_time, fall_reason; a simulation that blew up
    fell with fall_reason 'diverged'), diverged (and how: divergence), interrupted; its simulated and wall time."""
    return {
        "fell": bool(info.get("fell", False)),
        "fall_time": info.get("fall_time"),
        "fall_reason": info.get("fall_reason", ""),
        "diverged": bool(info.get("diverged", False)),
        "divergence": info.get("divergence", ""),
        "interrupted": bool(info.get("interrupted", False)),
        "sim_time": float(info.get("sim_time", 0.0)),
        "wall_time": float(info.get("wall_time", float("nan"))),
    }


# The numbers each of the functions below puts at the top level of metrics.json (an object kind declares its own:
# ``ManipulatedObject.metric_names``): what a study may collect (lomanip.sweep), a name not here refused up front.
RUN_METRICS = ("fall_time", "max_base_tilt_deg", "zmp_in_support_ratio", "zmp_in_planned_support_ratio",
               "dcm_error_rms", "dcm_error_st_rms", "dcm_error_balance_rms", "zmp_error_rms", "com_error_rms",
               "final_base_error_m", "final_base_yaw_error_deg", "foot_slip_m", "com_drift_m", "qp_saturated_ratio",
               "sim_time", "wall_time", "realtime_factor", "peak_torque_ratio")  # closed_loop_metrics
# analysis_metrics: the first force phase's, at the top level too
PHASE_METRICS = ("zmp_x_rms_dev", "zmp_y_rms_dev", "zmp_x_peak_dev", "zmp_y_peak_dev", "com_offset_x",
                 "expected_com_offset_x", "com_offset_y", "expected_com_offset_y")
OBJECT_METRICS = ("object_final_error_m", "object_max_error_m", "object_final_yaw_error_deg", "object_max_tilt_deg",
                  "object_grasp_error_max_m", "object_grasp_error_max_deg", "hand_force_err_rms")  # object_metrics


def closed_loop_metrics(log: Log, info: dict, base_offset: np.ndarray, sole_points: np.ndarray,
                        final_midpoint: np.ndarray) -> dict:
    """Balance, tracking and timing metrics of a closed-loop run. ``base_offset``: the base's position relative to the
    CoM in the initial configuration (start feet-midpoint frame); ``final_midpoint``: the plan's final feet midpoint
    (x, y, yaw). The base's planned final place is the PG's final CoM plus that offset, turned with the final yaw (a
    robot that leans against a load keeps its base where the lean puts it)."""
    est, pg, st = log.est, log.pg, log.st
    base = est.base_pose
    settled = log.time >= min(0.5, log.time[-1])
    dcm_err = est.dcm - pg.dcm
    com_err = est.com[:, :2] - pg.com[:, :2]
    R = rotation_rpy((0.0, 0.0, final_midpoint[2]))
    planned_base = pg.com[-1, :2] + (R @ base_offset)[:2]
    yaw_err = math.degrees(math.atan2(math.sin(base[-1, 5] - final_midpoint[2]), math.cos(base[-1, 5] - final_midpoint[2])))
    outcome = run_outcome(info | {"sim_time": info.get("sim_time", log.time[-1])})
    wall = outcome["wall_time"]
    peaks = torque_peaks(log)
    closest = max(peaks, key=lambda j: peaks[j][0] / peaks[j][1], default=None)
    torque = {} if closest is None else {
        # the joint whose torque came closest to its effort limit, and how close (1: at the limit)
        "peak_torque_ratio": peaks[closest][0] / peaks[closest][1],
        "peak_torque_joint": closest,
    }
    return {
        "fell": outcome["fell"],
        "fall_time": outcome["fall_time"],
        "fall_reason": outcome["fall_reason"],
        "diverged": outcome["diverged"],
        "divergence": outcome["divergence"],
        "max_base_tilt_deg": float(tilt_deg(base[:, 3:]).max()),
        "zmp_in_support_ratio": zmp_in_support_ratio(log, sole_points, settled),
        "zmp_in_planned_support_ratio": zmp_in_support_ratio(log, sole_points, settled, include_loaded=False),
        "dcm_error_rms": rms(dcm_err[settled]),
        "dcm_error_st_rms": rms(st.dcm_error[settled]),
        # against (19a) with this run's *measured* gamma_bar_L (as the ST logs it, clamped; the clamp never acts in the
        # shipped scenarios), whether or not the run's ST compensates: the target the full ST would track given the
        # hand wrenches this run feels, defined alike for the full method and its ablations
        "dcm_error_balance_rms": rms(dcm_err[settled] + st.gamma_error_low[settled]),
        "zmp_error_rms": rms(est.zmp[settled] - pg.zmp[settled]),
        "com_error_rms": rms(com_err[settled]),
        "final_base_error_m": float(np.linalg.norm(base[-1, :2] - planned_base)),
        "final_base_yaw_error_deg": abs(yaw_err),
        "foot_slip_m": foot_slip(log),
        # the largest distance of the measured CoM from where it started (a standing robot's drift)
        "com_drift_m": float(np.linalg.norm(est.com - est.com[0], axis=1).max()),
        "qp_saturated_ratio": float(np.mean(log.qp.saturated[:, 0] > 0.5)),
        "sim_time": outcome["sim_time"],
        "wall_time": outcome["wall_time"],
        "realtime_factor": outcome["sim_time"] / wall if wall > 0 else float("nan"),
    } | torque | {"interrupted": outcome["interrupted"]}


def fitted_amplitude(t: np.ndarray, y: np.ndarray, period: float) -> float:
    """Amplitude of the ``period`` sinusoid in y(t) (least squares with an offset)."""
    basis = np.stack([np.sin(2 * np.pi * t / period), np.cos(2 * np.pi * t / period), np.ones_like(t)], axis=1)
    c = np.linalg.lstsq(basis, y, rcond=None)[0]
    return float(np.hypot(c[0], c[1]))


def window_mask(log: Log, start: float, end: float) -> np.ndarray:
    return (log.time >= start) & (log.time < end)


def force_phase_metrics(log: Log, start: float, end: float) -> dict:
    """Over a window: the ZMP's deviation from the reference foot ZMP; the CoM's mean offset in x and y from kappa
    times the reference foot ZMP, the lean the hand wrenches ask for, whose expected value is the mean -gamma (eq. 9:
    the CoM follows the ext-ZMP kappa z - gamma; the stepping's own sway averages out of both); the lateral CoM sway
    amplitude about the feet midpoint."""
    m = window_mask(log, start, end)
    if not m.any():
        return {}
    ref, est = log.ref, log.est
    feet = log.foot_poses()[m]
    dev = est.zmp[m] - ref.zmp_ref[m]
    mid = 0.5 * (feet[:, 0, :2] + feet[:, 1, :2])
    com = est.com[m, :2]
    lean = com - ref.kappa[m, :1] * ref.zmp_ref[m]
    sway = est.com[m, 1] - mid[:, 1]
    return {
        "start": start,
        "end": end,
        "zmp_x_rms_dev": float(np.sqrt(np.mean(dev[:, 0] ** 2))),
        "zmp_y_rms_dev": float(np.sqrt(np.mean(dev[:, 1] ** 2))),
        "zmp_x_peak_dev": float(np.abs(dev[:, 0]).max()),
        "zmp_y_peak_dev": float(np.abs(dev[:, 1]).max()),
        "com_offset_x": float(np.mean(lean[:, 0])),
        "expected_com_offset_x": float(np.mean(-ref.gamma[m, 0])),
        "com_offset_y": float(np.mean(lean[:, 1])),
        "expected_com_offset_y": float(np.mean(-ref.gamma[m, 1])),
        "com_sway_y_amp": float(0.5 * (sway.max() - sway.min())),
        "kappa_ref": float(np.mean(ref.kappa[m, 0])),
    }


def disturbance_window_metrics(log: Log, start: float, end: float, period: float) -> dict:
    """Test case 3, per disturbance period: CoM and ZMP errors against the PG (x), and the share of gamma_bar's
    amplitude carried by its low (CoM strategy) and high (ZMP strategy) parts."""
    m = window_mask(log, start, end)
    if not m.any():
        return {}
    t = log.time[m]
    est, pg, st = log.est, log.pg, log.st
    amp = fitted_amplitude(t, st.gamma_error[m, 0], period)
    out = {
        "start": start,
        "end": end,
        "period": period,
        "com_err_rms": float(np.sqrt(np.mean((est.com[m, 0] - pg.com[m, 0]) ** 2))),
        "zmp_err_rms": float(np.sqrt(np.mean((est.zmp[m, 0] - pg.zmp[m, 0]) ** 2))),
        "dcm_err_rms": float(np.sqrt(np.mean((est.dcm[m, 0] - pg.dcm[m, 0]) ** 2))),
        "gamma_bar_amplitude": amp,
        "gamma_L_share": fitted_amplitude(t, st.gamma_error_low[m, 0], period) / amp if amp > 0 else 0.0,
        "gamma_H_share": fitted_amplitude(t, st.gamma_error_high[m, 0], period) / amp if amp > 0 else 0.0,
    }
    return out


def force_error_response(log: Log, start: float, end: float, axis: int = 0) -> dict:
    """How the loop answers a sustained force error over [start, end): window means (one axis) of gamma_bar, the DCM
    error the ST feeds back (xi_bar', 19b) and the command and measured ZMP against the PG's.

    ``zmp_overshoot`` = mean(z^a - z^d) / mean(z^c - z^d): 1 where the foot ZMP follows its command as the ST's model
    (15) assumes, > 1 where the robot's own stiffness balances part of the force error. ``dcm_per_gamma`` =
    mean(xi_bar') / mean(gamma_bar); with the ZMP model (15) and no compensation the steady state of (14), (26) is
    1 / (kappa k_tilde_p - 1) = 1 / (k_p - 1) with the gains (25) (4 at the paper's k_p = 1.25)."""
    m = window_mask(log, start, end)
    if not m.any():
        return {}

    def mean(signal: np.ndarray, ref: np.ndarray | None = None) -> float:
        x = signal[m, axis]
        return float(np.mean(x if ref is None else x - ref[m, axis]))

    est, pg, st = log.est, log.pg, log.st
    gamma, dcm = mean(st.gamma_error), mean(st.dcm_error)
    zc, za = mean(st.zmp_command, pg.zmp), mean(est.zmp, pg.zmp)
    return {
        "start": start,
        "end": end,
        "gamma_bar": gamma,
        "gamma_bar_low": mean(st.gamma_error_low),
        "dcm_error_st": dcm,
        "dcm_error_pg": mean(est.dcm, pg.dcm),
        "zmp_command_error": zc,
        "zmp_error": za,
        "zmp_overshoot": za / zc if zc != 0.0 else float("nan"),
        "dcm_per_gamma": dcm / gamma if gamma != 0.0 else float("nan"),
    }


def analysis_metrics(log: Log, analysis) -> dict:
    """The windows of a scenario's ``analysis`` section (lomanip.config.AnalysisConfig); the first force phase's
    numbers are also given at the top level."""
    out: dict = {}
    phases = {}
    for w in analysis.force_phases:
        phases[w.name or f"{w.start:g}-{w.end:g}"] = force_phase_metrics(log, w.start, min(w.end, log.time[-1] + 1e-9))
    if phases:
        out["force_phases"] = phases
        first = next(iter(phases.values()))
        for k in PHASE_METRICS:
            if k in first:
                out[k] = first[k]
        out["com_sway_y_amp"] = {name: p.get("com_sway_y_amp") for name, p in phases.items()}
    periods = {}
    for w in analysis.disturbance_windows:
        periods[w.name or f"{w.period:g}s"] = disturbance_window_metrics(log, w.start, min(w.end, log.time[-1] + 1e-9),
                                                                         w.period)
    if periods:
        out["disturbance_windows"] = periods
    return out


def object_metrics(log: Log, held: tuple[str, ...] = HANDS) -> dict:
    """Metrics of the manipulated object, whatever its kind, from the observed pose ``object.pose`` against the
    planned one ``ref.object_pose``:

    - ``object_final_error_m`` / ``object_final_yaw_error_deg``: the object at the end of the log against the plan
      then; ``object_max_error_m``: the largest horizontal distance from its planned position over the run;
      ``object_max_tilt_deg``;
    - ``object_grasp_error_max_m`` / ``object_grasp_error_max_deg``: the largest deviation of the object's pose
      relative to the measured hands that hold it (``held``) from the planned relative pose (how far it slips or
      swings in the grasp; with one hand, relative to its position, the orientation against the plan's);
    - ``hand_force_err_rms``: RMS over time and hands of |f_measured - f_reference| [N] (from 0.5 s on).
    """
    pose, plan, t = log.object.pose, log.ref.object_pose, log.time
    yaw_err = math.degrees(math.atan2(math.sin(pose[-1, 5] - plan[-1, 5]), math.cos(pose[-1, 5] - plan[-1, 5])))
    positions, _, forces = log.hand_wrenches()
    _, planned_forces = log.planned_hand_wrenches()
    planned_poses = log.hand_poses()
    settled = t >= min(0.5, t[-1])
    err = forces - planned_forces
    measured_hands = [positions[:, HANDS.index(h)] for h in held]
    planned_hands = [planned_poses[:, HANDS.index(h), :3] for h in held]
    measured_grasp = _relative_to_hands(pose, *measured_hands)
    planned_grasp = _relative_to_hands(plan, *planned_hands)
    dp = np.linalg.norm(measured_grasp[0] - planned_grasp[0], axis=1)
    dR = np.einsum("nji,njk->nik", measured_grasp[1], planned_grasp[1])
    angle = np.degrees(np.arccos(np.clip((np.trace(dR, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)))
    return {
        "object_final_error_m": float(np.linalg.norm(pose[-1, :2] - plan[-1, :2])),
        "object_max_error_m": float(np.linalg.norm(pose[:, :2] - plan[:, :2], axis=1).max()),
        "object_final_yaw_error_deg": abs(yaw_err),
        "object_max_tilt_deg": float(tilt_deg(pose[:, 3:6]).max()),
        "object_grasp_error_max_m": float(dp.max()),
        "object_grasp_error_max_deg": float(angle.max()),
        "hand_force_err_rms": float(np.sqrt(np.mean(np.sum(err[settled] ** 2, axis=2)))),
    }


def _relative_to_hands(pose: np.ndarray, *hands: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The object's position (N, 3) and rotation (N, 3, 3) in the frame the hands span: with two, origin between
    them, y from the right hand to the left, z as near the world's vertical as y allows; with one, at the hand with
    the world's axes."""
    R_wo = np.stack([rotation_rpy(row) for row in pose[:, 3:6]])
    if len(hands) == 1:
        return pose[:, :3] - hands[0], R_wo
    left, right = hands
    y = left - right
    y /= np.maximum(np.linalg.norm(y, axis=1), 1e-12)[:, None]
    z = np.array([0.0, 0.0, 1.0]) - y[:, 2:3] * y
    z /= np.maximum(np.linalg.norm(z, axis=1), 1e-12)[:, None]
    x = np.cross(y, z)
    R_wh = np.stack([x, y, z], axis=2)  # columns: the hand frame's axes in world
    origin = 0.5 * (left + right)
    position = np.einsum("nji,nj->ni", R_wh, pose[:, :3] - origin)
    return position, np.einsum("nji,njk->nik", R_wh, R_wo)
