#!/usr/bin/env python3
"""Run every robot's own scenarios (``diagrams/<robot>_*.yaml``, for each robot model but the default one whose URDF
is installed), and a few variants, and write docs/robots.md: per robot and run, whether it stood, the acceptance
numbers of tests/robot_acceptance.py and the joint that came closest to its effort limit; the joints that reached
their limits (for a run that fell: just before the fall).

    python scripts/robots_report.py [--jobs 2] [--out runs/robots] [--docs docs] [--from-runs]

``--from-runs`` rewrites docs/robots.md from the runs already in ``--out``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from report import Runner, table

from lomanip.config import load_scenario
from lomanip.config.paths import DIAGRAMS_DIR, MODELS_DIR
from lomanip.logs import Log
from lomanip.metrics import torque_peaks
from lomanip.robot import DEFAULT_ROBOT, load_robot_model, robot_available, urdf_mass

BINDING = 0.99  # a joint at or above this fraction of its effort limit is at its limit
BEFORE_FALL = 0.5  # s before a fall in which the joints at their limits are listed
ACCEPTANCE = ("stand", "step_in_place", "walk", "test_case_1", "cart_pushing")  # tests/robot_acceptance.py's
ORDER = ("stand", "step_in_place", "walk", "test_case_1", "test_case_2", "test_case_3", "cart_pushing")
# runs besides the scenarios themselves: label -> (scenario, --set switches)
VARIANTS = {
    # test case 2 with Talos' hands where its nominal posture holds them, 0.43 m ahead (the scenario: 0.25 m)
    "talos_test_case_2-nominal_hands": ("talos_test_case_2",
                                        ["plan.left_hand.position=null", "plan.right_hand.position=null"]),
}


def robot_scenarios() -> dict[str, list[str]]:
    """robot -> its scenario names, for the robots other than the default one that have scenarios and are installed."""
    out = {}
    for model in sorted(MODELS_DIR.glob("*.yaml")):
        name = model.stem
        if name == DEFAULT_ROBOT or "urdf:" not in model.read_text():
            continue
        stems = [p.stem for p in DIAGRAMS_DIR.glob(f"{name}_*.yaml")]
        rank = {f"{name}_{s}": i for i, s in enumerate(ORDER)}
        stems = sorted(stems, key=lambda s: (rank.get(s, len(ORDER)), s))
        stems += [label for label, (scenario, _) in VARIANTS.items() if scenario in stems]
        if stems and robot_available(name):
            out[name] = stems
    return out


def at_limits(log: Log, start: float = -math.inf, end: float = math.inf) -> list[str]:
    """The joints whose torque reached BINDING of their effort limit between ``start`` and ``end``."""
    return [f"{j} ({lim:g} N m)" for j, (p, lim) in torque_peaks(log, start, end).items() if p >= BINDING * lim]


def mm(v) -> str:
    return "-" if v is None else f"{1000.0 * v:.1f}"


def row(name: str, m: dict, standing: bool) -> list[str]:
    offset = (f"{mm(m['com_offset_x'])} / {mm(m['expected_com_offset_x'])}"
              if "expected_com_offset_x" in m and abs(m["expected_com_offset_x"]) > 1e-6 else "")
    stood = "fell at {:.2f} s".format(m["fall_time"]) if m["fell"] else "stood"
    peak = f"{m['peak_torque_joint']} {m['peak_torque_ratio']:.2f}" if "peak_torque_joint" in m else ""
    return [f"`{name}`", stood, f"{m['zmp_in_support_ratio']:.4f}", mm(m["dcm_error_rms"]), mm(m["foot_slip_m"]),
            f"{m['max_base_tilt_deg']:.2f}", mm(m["com_drift_m"]) if standing else "-", mm(m["final_base_error_m"]), offset,
            mm(m.get("object_max_error_m")), peak]


def robot_section(robot: str, stems: list[str], out: Path) -> str:
    model = load_robot_model(robot)
    header = ["run", "outcome", "ZMP in support", "DCM error rms [mm]", "foot slip [mm]", "max tilt [deg]",
              "CoM drift, standing [mm]", "final base error [mm]", "CoM offset x / -gamma_x [mm]", "cart max error [mm]",
              "closest to its limit (torque / limit)"]
    rows, closest, falls, n_joints = [], {}, [], "?"
    for stem in stems:
        run = out / stem
        if not (run / "metrics.json").exists():
            rows.append([f"`{stem}`", "not run"] + [""] * (len(header) - 2))
            continue
        m = json.loads((run / "metrics.json").read_text())
        log = Log.load(run / "log.npz")
        n_joints = len(log.meta["actuators"]["joints"])
        cfg = load_scenario(run / "config.yaml")
        rows.append(row(stem, m, cfg.plan.footsteps.kind == "none" and cfg.object.kind == "none"))
        if m["fell"]:
            binding = at_limits(log, m["fall_time"] - BEFORE_FALL, m["fall_time"])
            falls.append(f"- `{stem}` fell at {m['fall_time']:.2f} s ({m['fall_reason']}); at their effort limits in "
                         f"the {BEFORE_FALL:g} s before: {', '.join(binding) or 'none'}.")
            continue
        binding = at_limits(log)
        if binding:
            falls.append(f"- `{stem}` stood with these joints at their effort limits at times: {', '.join(binding)}.")
        if stem not in {f"{robot}_{s}" for s in ACCEPTANCE}:
            continue
        for joint, (peak, limit) in torque_peaks(log).items():
            closest[joint] = max(closest.get(joint, (0.0, limit)), (peak, limit))
    top = sorted(closest.items(), key=lambda kv: -kv[1][0] / kv[1][1])[:5]
    lines = [f"## {model.description}", "",
             f"Mass {urdf_mass(model):.1f} kg, {n_joints} actuated joints, `models/{robot}.yaml`.", "",
             table(header, rows), ""]
    if top:
        lines += [f"Closest to their effort limits over the runs of {', '.join(ACCEPTANCE)}: "
                  + ", ".join(f"{j} {p:.1f} / {lim:g} N m" for j, (p, lim) in top) + ".", ""]
    lines += falls + ([""] if falls else [])
    return "\n".join(lines)


def write_doc(scenarios: dict, out: Path, docs: Path) -> Path:
    parts = ["# Other robots", "",
             "Generated by `python scripts/robots_report.py`: each robot's own scenarios (`diagrams/<robot>_*.yaml`) in "
             "the closed loop, with the acceptance numbers of `tests/robot_acceptance.py`. Torques are what the plant "
             "applied at the controller ticks (feed-forward and PD servos), against each joint's effort limit from "
             "the robot's URDF.", ""]
    parts += [robot_section(robot, stems, out) for robot, stems in scenarios.items()]
    path = docs / "robots.md"
    path.write_text("\n".join(parts).rstrip() + "\n")
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path("runs/robots"))
    ap.add_argument("--docs", type=Path, default=Path("docs"))
    ap.add_argument("--from-runs", action="store_true")
    args = ap.parse_args(argv)
    scenarios = robot_scenarios()
    if not scenarios:
        print("no robot other than the default one is installed: pip install -e '.[robots]'", file=sys.stderr)
        return 2
    if not args.from_runs:
        args.out.mkdir(parents=True, exist_ok=True)
        tasks = []
        for stem in (stem for stems in scenarios.values() for stem in stems):
            scenario, sets = VARIANTS.get(stem, (stem, []))
            tasks.append((stem, ["run", scenario, "--out", str(args.out / stem), "--quiet",
                                 *(x for s in sets for x in ("--set", s))]))
        try:
            Runner(args.jobs).run_all(tasks)
        except KeyboardInterrupt:
            return 130
    print(f"wrote {write_doc(scenarios, args.out, args.docs)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
