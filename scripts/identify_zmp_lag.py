#!/usr/bin/env python3
"""Identify the ZMP lag rho of eq. (15) on the simulated, standing JVRC-1.

Steps are added to the stabilizer's command ZMP z^c (+-2 cm in x, then in y) while the robot stands; the command goes
through the real chain (ST -> wrench QP -> foot damping -> IK -> plant) and the actual ZMP z^a is measured from the
foot F/T sensors. The first-order lag (15), dz^a/dt = rho (z^c - z^a), is fitted to the logged (z^c, z^a) pairs in
the window that follows each step (``--window``, 0.1 s: after it the DCM dynamics, which the lag model leaves out, take
over as the CoM starts to move) by least squares on its exact discretisation
z^a[k+1] - z^a[k] = (1 - exp(-rho dt)) (z^c[k] - z^a[k]); the fit error is the RMS difference, over those windows,
between the measured z^a and the lag model driven by the logged z^c.
rho depends on the controller period: ``--set controller.period=0.005`` identifies it there (models/<robot>.yaml keeps one per
period). When the measured ZMP moves past the command within one tick the fit saturates at alpha = 1 - 1e-12
(rho = 27.6 / dt): no first-order lag is slower than the loop, and the term dgamma_bar_H / (kappa rho) of (26) vanishes.

    python scripts/identify_zmp_lag.py [--scenario stand] [--step 0.02] [--json FILE]
"""

import argparse
import json
import math
import sys

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from lomanip.config import load_scenario, resolve_scenario_path
from lomanip.diagram import build_closed_loop
from lomanip.overrides import apply_overrides


def step_excitation(step: float, t0: float = 1.5, hold: float = 1.5):
    """+step, 0, -step, 0 in x, then the same in y, each held ``hold`` s from ``t0``."""
    times, values = [0.0], [[0.0, 0.0]]
    t = t0
    for axis in (0, 1):
        for sign in (1.0, 0.0, -1.0, 0.0):
            v = [0.0, 0.0]
            v[axis] = sign * step
            times.append(t)
            values.append(v)
            t += hold
    times.append(t)
    values.append([0.0, 0.0])
    return PiecewisePolynomial.ZeroOrderHold(times, np.array(values).T), t


def fit_first_order_lag(segments: list[tuple[np.ndarray, np.ndarray]], dt: float) -> tuple[float, float]:
    """rho [rad/s] of dz_a/dt = rho (z_c - z_a) by least squares over ``segments`` of (z_c (N, d), z_a (N, d));
    returns (rho, RMS fit error [m] of the model simulated from each segment's first z_a)."""
    dz = np.concatenate([(za[1:] - za[:-1]).ravel() for zc, za in segments])
    e = np.concatenate([(zc[:-1] - za[:-1]).ravel() for zc, za in segments])
    alpha = float(e @ dz / (e @ e))
    alpha = min(max(alpha, 1e-9), 1.0 - 1e-12)
    rho = -math.log(1.0 - alpha) / dt
    sq, n = 0.0, 0
    for zc, za in segments:
        model = za[0].copy()
        for k in range(za.shape[0] - 1):
            model = model + alpha * (zc[k] - model)
            sq += float(np.sum((model - za[k + 1]) ** 2))
            n += 1
    return rho, math.sqrt(sq / max(n, 1))


def identify(scenario: str = "stand", step: float = 0.02, sets=(), window: float = 0.1) -> dict:
    cfg = apply_overrides(load_scenario(resolve_scenario_path(scenario)), list(sets))
    excitation, t_end = step_excitation(step)
    cfg = apply_overrides(cfg, [f"duration={t_end + 0.5}"])
    loop = build_closed_loop(cfg, zmp_offset=excitation)
    log, info = loop.simulate()
    if info["fell"]:
        raise RuntimeError(f"the robot fell at {info['fall_time']:.2f} s during identification")
    z_c, z_a = log.st.zmp_command, log.est.zmp
    n = int(round(window / cfg.controller.period))
    jumps = [k for k in range(1, log.time.size) if np.abs(excitation.value(log.time[k]) - excitation.value(log.time[k - 1])).max() > 1e-9]
    segs = {axis: [] for axis in (0, 1)}
    for k in jumps:
        axis = int(np.argmax(np.abs(excitation.value(log.time[k]) - excitation.value(log.time[k - 1])).ravel()))
        segs[axis].append((z_c[k - 1 : k + n, [axis]], z_a[k - 1 : k + n, [axis]]))
    rho, err = fit_first_order_lag(segs[0] + segs[1], cfg.controller.period)
    per_axis = [fit_first_order_lag(segs[i], cfg.controller.period)[0] for i in (0, 1)]
    return {"rho": rho, "fit_rms_error_m": err, "rho_x": per_axis[0], "rho_y": per_axis[1], "step_m": step,
            "window_s": window, "steps": len(jumps)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="stand")
    ap.add_argument("--step", type=float, default=0.02)
    ap.add_argument("--window", type=float, default=0.1)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    r = identify(args.scenario, args.step, args.set, args.window)
    print(f"rho = {r['rho']:.1f} rad/s (x {r['rho_x']:.1f}, y {r['rho_y']:.1f}) from {r['steps']} steps of "
          f"{1000 * r['step_m']:.0f} mm; RMS fit error {1000 * r['fit_rms_error_m']:.2f} mm over {r['window_s']} s windows")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(r, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
