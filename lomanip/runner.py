"""Run a closed-loop scenario and write its results: ``log.npz``, ``config.yaml`` (the resolved config),
``metrics.json`` and, if asked, the figures. A fall or an interruption ends the run early; the log so far, the metrics
(with ``fell``, ``fall_time``, ``interrupted``) and the figures are still written, all at once (``OutputDir``)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from lomanip import config as cfgmod
from lomanip.diagram import ClosedLoop, build_closed_loop
from lomanip.logs import Log
from lomanip.metrics import analysis_metrics, cart_metrics, closed_loop_metrics
from lomanip.outputs import OutputDir, check_output_dir
from lomanip.robot import nominal_configuration


def metric_inputs(loop: ClosedLoop) -> dict:
    """What metrics need besides the log: the nominal base offset from the feet midpoint, the soles' contact points
    and the plan's final feet midpoint."""
    robot = loop.control_robot
    q = nominal_configuration(robot, (0.0, 0.0, 0.0))
    steps = loop.plan.footsteps
    feet = steps.feet_before_step()[-1]
    mid = 0.5 * (feet["left"] + feet["right"])
    mid[2] = math.atan2(math.sin(feet["left"][2]) + math.sin(feet["right"][2]),
                        math.cos(feet["left"][2]) + math.cos(feet["right"][2]))
    return {
        "base_offset": np.array([q[4], q[5], 0.0]),
        "sole_points": np.asarray(robot.model.sole_contact_points, float),
        "final_midpoint": mid,
    }


def compute_metrics(log: Log, info: dict, inputs: dict, cfg: cfgmod.ScenarioConfig) -> dict:
    m = closed_loop_metrics(log, info, inputs["base_offset"], inputs["sole_points"], inputs["final_midpoint"])
    m["interrupted"] = bool(info.get("interrupted", False))
    m.update(analysis_metrics(log, cfg.analysis))
    if cfg.cart.enabled and "cart.pose" in log:
        from lomanip.cart import load_cart_model
        from lomanip.object_plan import CartTrajectory, yaw_of_deg

        traj = CartTrajectory(yaw_of_deg(cfg.cart.waypoints))
        m.update(cart_metrics(log, cfg.cart, load_cart_model(cfg.cart.model), traj.pose))
    return m


def run_scenario(cfg: cfgmod.ScenarioConfig, out: str | Path | None = None, progress: bool | str = False,
                 plot: bool = False, stop=None) -> tuple[Log, dict]:
    """Build and simulate ``cfg``'s closed loop; with ``out``, write its files there (``out`` is checked before
    anything is built, see ``lomanip.outputs``). ``stop``: a ``threading.Event`` that ends the run early."""
    if out is not None:
        check_output_dir(out)
    loop = build_closed_loop(cfg)
    log, info = loop.simulate(progress=progress, stop=stop)
    inputs = metric_inputs(loop)
    log.meta["metric_inputs"] = {k: np.asarray(v).tolist() for k, v in inputs.items()}
    metrics = compute_metrics(log, info, inputs, cfg)
    if out is not None:
        write_run(out, log, cfg, metrics, plot)
    return log, metrics


def write_run(out: str | Path, log: Log, cfg: cfgmod.ScenarioConfig, metrics: dict, plot: bool = False) -> Path:
    """log.npz, config.yaml, metrics.json (and the figures) into ``out``, replacing what was there at once."""
    with OutputDir(out) as staged:
        log.save(staged.path / "log.npz")
        (staged.path / "config.yaml").write_text(cfgmod.dump_scenario(cfg))
        (staged.path / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
        if plot:
            from lomanip.plots import plot_run

            plot_run(staged.path)
        return staged.commit()
