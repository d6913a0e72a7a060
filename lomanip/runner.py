"""Run a closed-loop scenario and write its results: ``log.npz``, ``config.yaml`` (the resolved config),
``metrics.json`` and, if asked, the figures. A fall, a simulation that blows up or an interruption ends the run early;
the log so far, the metrics (with ``fell``, ``fall_time``, ``fall_reason``, ``diverged``, ``interrupted``) and the
figures are still written, all at once (``OutputDir``). A run that blew up ("diverged") keeps its log up to its last
plausible row, its metrics are computed on that part, and any that is still beyond what a run can measure is null
(``lomanip.metrics.plausible_metrics``)."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from lomanip import config as cfgmod
from lomanip.diagram import BlockSpec, ClosedLoop, build_closed_loop
from lomanip.logs import Log
from lomanip.metrics import analysis_metrics, closed_loop_metrics, object_metrics, plausible_metrics, run_outcome
from lomanip.outputs import OutputDir, check_output_dir
from lomanip.plots import plot_run


def metric_inputs(loop: ClosedLoop) -> dict:
    """What metrics need besides the log: the base's offset from the CoM in the initial configuration (in the start
    feet-midpoint frame), the soles' contact points, the plan's final feet midpoint and the robot's weight [N]."""
    robot, setup = loop.control_robot, loop.setup
    ctx = robot.plant.CreateDefaultContext()
    robot.plant.SetPositions(ctx, robot.instance, setup.q0)
    com = robot.plant.CalcCenterOfMassPositionInWorld(ctx, [robot.instance])
    base = robot.plant.EvalBodyPoseInWorld(ctx, robot.base_body).translation()
    yaw0 = math.radians(setup.cfg.plan.midpoint[2])
    c, s = math.cos(yaw0), math.sin(yaw0)
    d = base - com
    steps = loop.plan.footsteps
    feet = steps.feet_before_step()[-1]
    mid = 0.5 * (feet["left"] + feet["right"])
    mid[2] = math.atan2(math.sin(feet["left"][2]) + math.sin(feet["right"][2]),
                        math.cos(feet["left"][2]) + math.cos(feet["right"][2]))
    return {
        "base_offset": np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], 0.0]),
        "sole_points": np.asarray(robot.model.sole_contact_points, float),
        "final_midpoint": mid,
        "weight": loop.robot_weight,
    }


def compute_metrics(log: Log, info: dict, inputs: dict, cfg: cfgmod.ScenarioConfig, obj=None) -> dict:
    """Every metric of metrics.json: the closed loop's, the analysis windows', and the object's (generic, then its
    kind's own). A run that blew up (``info["diverged"]``) has only its plausible ones, the others null (a log cut
    before its first row has the outcome alone)."""
    if log.time.size == 0:
        return run_outcome(info)
    m = closed_loop_metrics(log, info, inputs["base_offset"], inputs["sole_points"], inputs["final_midpoint"])
    m.update(analysis_metrics(log, cfg.analysis))
    if obj is not None and "object.pose" in log:
        m.update(object_metrics(log, obj.held_hands))
        m.update(obj.metrics(log, inputs))
    return plausible_metrics(m, inputs["weight"]) if m["diverged"] else m


def run_scenario(cfg: cfgmod.ScenarioConfig, out: str | Path | None = None, progress: bool | str = False,
                 plot: bool = False, stop=None, blocks: Sequence[BlockSpec] = ()) -> tuple[Log, dict]:
    """Build and simulate ``cfg``'s closed loop; with ``out``, write its files there (``out`` is checked before
    anything is built, see ``lomanip.outputs``; config.yaml is the resolved scenario). ``stop``: a
    ``threading.Event`` that ends the run early. ``blocks``: more blocks in the loop (``build_closed_loop``)."""
    if out is not None:
        check_output_dir(out, kind="run")
    loop = build_closed_loop(cfg, blocks)
    log, info = loop.simulate(progress=progress, stop=stop)
    inputs = metric_inputs(loop)
    log.meta["metric_inputs"] = {k: np.asarray(v).tolist() for k, v in inputs.items()}
    metrics = compute_metrics(log, info, inputs, loop.cfg, loop.setup.object)
    if out is not None:
        write_run(out, log, loop.cfg, metrics, plot)
    return log, metrics


def write_run(out: str | Path, log: Log, cfg: cfgmod.ScenarioConfig, metrics: dict, plot: bool = False) -> Path:
    """log.npz, config.yaml, metrics.json (and the figures) into ``out``, replacing what was there at once."""
    with OutputDir(out, kind="run") as staged:
        log.save(staged.path / "log.npz")
        (staged.path / "config.yaml").write_text(cfgmod.dump_scenario(cfg))
        (staged.path / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
        if plot:
            plot_run(staged.path)
        return staged.commit()
