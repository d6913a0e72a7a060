#!/usr/bin/env python3
"""Run every scenario and ablation the README reports, write their runs and figures, print the README's tables.

    python scripts/report.py [--only test_case_1,...] [--out runs/report] [--jobs 2] [--docs docs]

Each run goes to OUT/<label>/ (log.npz, config.yaml, metrics.json, figures); the figures the README shows are copied
to docs/; the tables are printed as Markdown and written to OUT/tables.md.
"""

import argparse
import json
import shutil
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

VARIANTS = {
    "stand": [("stand", [])],
    "step_in_place": [("step_in_place", [])],
    "walk": [("walk", [])],
    "test_case_1": [
        ("test_case_1", []),
        ("test_case_1-pg_ignores_hands", ["pg.hand_wrenches=ignore"]),
        ("test_case_1-conventional", ["pg.hand_wrenches=ignore", "st.force_error_compensation=false"]),
    ],
    "test_case_2": [("test_case_2", []), ("test_case_2-kappa_one", ["pg.kappa=one"])],
    "test_case_3": [("test_case_3", []), ("test_case_3-no_compensation", ["st.force_error_compensation=false"])],
    "cart_pushing": [
        ("cart_pushing", []),
        ("cart_pushing-no_compensation", ["st.force_error_compensation=false"]),
        ("cart_pushing-pg_ignores_hands", ["pg.hand_wrenches=ignore"]),
        ("cart_pushing-both_off", ["pg.hand_wrenches=ignore", "st.force_error_compensation=false"]),
    ],
    "cart_pushing_turn": [("cart_pushing_turn", [])],
    "cart_pushing_high_friction": [("cart_pushing_high_friction", [])],
    "cart_pushing_friction_change": [("cart_pushing_friction_change", [])],
    "cart_pushing_sticky_region": [
        ("cart_pushing_sticky_region", []),
        ("cart_pushing_sticky_region-no_compensation", ["st.force_error_compensation=false"]),
        ("cart_pushing_sticky_region-pg_ignores_hands", ["pg.hand_wrenches=ignore"]),
    ],
}


def scenario_of(label: str) -> str:
    return label.split("-")[0]


def run_one(args):
    label, sets, out = args
    from lomanip.config import load_scenario, resolve_scenario_path
    from lomanip.overrides import apply_overrides
    from lomanip.plots import plot_run
    from lomanip.runner import run_scenario

    cfg = apply_overrides(load_scenario(resolve_scenario_path(scenario_of(label))), sets)
    _, metrics = run_scenario(cfg, Path(out) / label)
    plot_run(Path(out) / label)
    return label, metrics


def fmt(v, unit=""):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return f"{v:.4g}{unit}"


def tables(results: dict) -> str:
    lines = ["| run | fell | max tilt [deg] | DCM err RMS [m] | ZMP x dev RMS [m] | ZMP y dev RMS [m] | "
             "CoM offset x [m] (expected) | real-time factor |",
             "|---|---|---|---|---|---|---|---|"]
    for label, m in results.items():
        fell = f"yes ({m['fall_time']:.2f} s)" if m["fell"] else "no"
        off = f"{fmt(m.get('com_offset_x'))} ({fmt(m.get('expected_com_offset_x'))})" if "com_offset_x" in m else "-"
        lines.append(f"| {label} | {fell} | {fmt(m['max_base_tilt_deg'])} | {fmt(m['dcm_error_rms'])} | "
                     f"{fmt(m.get('zmp_x_rms_dev'))} | {fmt(m.get('zmp_y_rms_dev'))} | {off} | "
                     f"{fmt(m['realtime_factor'])} |")
    extra = []
    for label, m in results.items():
        for name, p in (m.get("force_phases") or {}).items():
            extra.append(f"| {label} | {name} | {fmt(p.get('kappa_ref'))} | {fmt(p.get('zmp_x_peak_dev'))} | "
                         f"{fmt(p.get('zmp_y_rms_dev'))} | {fmt(p.get('com_sway_y_amp'))} |")
    if extra:
        lines += ["", "| run | phase | kappa | ZMP x peak dev [m] | ZMP y dev RMS [m] | CoM sway y amplitude [m] |",
                  "|---|---|---|---|---|---|"] + extra
    per = []
    for label, m in results.items():
        for name, p in (m.get("disturbance_windows") or {}).items():
            per.append(f"| {label} | {name} | {fmt(p['com_err_rms'])} | {fmt(p['zmp_err_rms'])} | "
                       f"{fmt(p['dcm_err_rms'])} | {fmt(p['gamma_L_share'])} | {fmt(p['gamma_H_share'])} |")
    if per:
        lines += ["", "| run | period | CoM err RMS [m] | ZMP err RMS [m] | DCM err RMS [m] | gamma_L share | "
                  "gamma_H share |", "|---|---|---|---|---|---|---|"] + per
    carts = [(label, m) for label, m in results.items() if "cart_final_error_m" in m]
    if carts:
        lines += ["", "| run | fell | base tilt [deg] | cart final err [m] | cart tilt [deg] | hand force err RMS [N] | "
                  "DCM err RMS vs PG [m] | vs ST target [m] | vs balance [m] | ZMP err RMS [m] | real-time factor |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for label, m in carts:
            fell = f"yes ({m['fall_time']:.2f} s)" if m["fell"] else "no"
            lines.append(f"| {label} | {fell} | {fmt(m['max_base_tilt_deg'])} | {fmt(m['cart_final_error_m'])} | "
                         f"{fmt(m['cart_max_tilt_deg'])} | {fmt(m['hand_force_err_rms'])} | {fmt(m['dcm_error_rms'])} | "
                         f"{fmt(m['dcm_error_st_rms'])} | {fmt(m['dcm_error_balance_rms'])} | {fmt(m['zmp_error_rms'])} | "
                         f"{fmt(m['realtime_factor'])} |")
        lines += ["", "| run | region | mu | sliding time [s] | measured push [N] | mu N + m a [N] | error |",
                  "|---|---|---|---|---|---|---|"]
        for label, m in carts:
            for name, r in m["regions"].items():
                lines.append(f"| {label} | {name} | {fmt(r['friction'])} | {fmt(r['duration'])} | "
                             f"{fmt(r['push_mean'])} | {fmt(r['expected_push'])} | {100 * r['push_rel_error']:+.1f} % |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", help="comma-separated groups of " + ", ".join(VARIANTS))
    ap.add_argument("--out", default="runs/report")
    ap.add_argument("--docs", default="docs")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    groups = args.only.split(",") if args.only else list(VARIANTS)
    jobs = [(label, sets, args.out) for g in groups for label, sets in VARIANTS[g]]
    results = {}
    with ProcessPoolExecutor(args.jobs) as ex:
        for label, metrics in ex.map(run_one, jobs):
            results[label] = metrics
            print(f"done {label}", file=sys.stderr, flush=True)
    text = tables(results)
    print(text)
    out = Path(args.out)
    (out / "tables.md").write_text(text + "\n")
    (out / "metrics.json").write_text(json.dumps(results, indent=2))
    docs = Path(args.docs)
    docs.mkdir(exist_ok=True)
    for label in results:
        if "-" in label:  # ablations: figures stay in OUT
            continue
        for fig in (out / label).glob("*.png"):
            shutil.copy(fig, docs / f"{label}-{fig.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
