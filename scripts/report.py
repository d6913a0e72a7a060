#!/usr/bin/env python3
"""Run every scenario and ablation the docs report; write docs/results.md, the figures in docs/, and the tables.

    python scripts/report.py [--only GROUP,...] [--out runs/report] [--jobs 2] [--docs docs]
    python scripts/report.py --from-runs runs/report [--only GROUP,...] [--docs docs]

Each run is ``lomanip run SCENARIO --out OUT/<label> [--set ...]`` (log.npz, config.yaml, metrics.json, figures);
``lomanip plan plan_demo`` and ``lomanip compare`` make the PG figure and the ablation overlays. The figures the docs
show are copied to DOCS/, the tables are printed as Markdown and written to OUT/tables.md (all metrics to
OUT/metrics.json).

DOCS/results.md is rewritten only when every group's metrics are available: run now, or found in OUT from an earlier
report (OUT/<label>/metrics.json). With ``--only``, the other groups are taken from OUT when they are there.
``--from-runs DIR`` simulates nothing: it reads DIR/<label>/metrics.json (and the logs, for the overlays) and writes
results.md and the figures from them. Never edit results.md by hand: change this script and regenerate it.

Exit status: 0 all runs done; 1 a run failed (its stderr is printed); 2 bad arguments; 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import shutil
import signal
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from pydrake.common.yaml import yaml_load

from lomanip.logs import Log
from lomanip.metrics import force_error_response

# group -> [(label, --set switches)]; a label's scenario is the part before the first '-'
GROUPS = {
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
    "carry_box": [
        ("carry_box", []),
        ("carry_box_heavy", []),
        ("carry_box_heavy-kappa_one", ["pg.kappa=one"]),
        ("carry_box_heavy-pg_ignores_hands", ["pg.hand_wrenches=ignore"]),
    ],
    "cart_pushing_uneven": [
        ("cart_pushing_uneven", []),
        ("cart_pushing_uneven-no_compensation", ["st.force_error_compensation=false"]),
    ],
    "bobbin_rolling": [
        ("bobbin_rolling", []),
        ("bobbin_rolling-conventional", ["pg.hand_wrenches=ignore", "st.force_error_compensation=false"]),
    ],
    "cart_pushing_sticky_region": [
        ("cart_pushing_sticky_region", []),
        ("cart_pushing_sticky_region-no_compensation", ["st.force_error_compensation=false"]),
        ("cart_pushing_sticky_region-pg_ignores_hands", ["pg.hand_wrenches=ignore"]),
    ],
}
SWITCHES = {label: sets for runs in GROUPS.values() for label, sets in runs}
PLAN = "plan_demo"  # an extra group: the PG alone (lomanip plan), for docs/plan_demo.png; no metrics

# figures in DOCS/: name -> (label, file in OUT/<label>/)
RUN_FIGURES = {
    "step_in_place-overview.png": ("step_in_place", "overview.png"),
    "walk-overview.png": ("walk", "overview.png"),
    "test_case_1-overview.png": ("test_case_1", "overview.png"),
    "test_case_2-overview.png": ("test_case_2", "overview.png"),
    "test_case_3-overview.png": ("test_case_3", "overview.png"),
    "test_case_3-gamma_split.png": ("test_case_3", "gamma_split.png"),
    "cart_pushing-object.png": ("cart_pushing", "object.png"),
    "cart_pushing_turn-object.png": ("cart_pushing_turn", "object.png"),
    "cart_pushing_friction_change-object.png": ("cart_pushing_friction_change", "object.png"),
    "carry_box_heavy-object.png": ("carry_box_heavy", "object.png"),
    "bobbin_rolling-object.png": ("bobbin_rolling", "object.png"),
    "cart_pushing_uneven-object.png": ("cart_pushing_uneven", "object.png"),
    "bobbin_rolling-overview.png": ("bobbin_rolling", "overview.png"),
    "plan_demo.png": (PLAN, "plan.png"),
}
# overlays (lomanip compare), written to OUT/<name> and copied to DOCS/: name -> [(label, legend)]
COMPARES = {
    "cart_pushing-compare.png": [("cart_pushing", "full"), ("cart_pushing-no_compensation", "no-compensation"),
                                 ("cart_pushing-pg_ignores_hands", "pg-ignores-hands"),
                                 ("cart_pushing-both_off", "both-off")],
    "cart_pushing_sticky_region-compare.png": [("cart_pushing_sticky_region", "full"),
                                               ("cart_pushing_sticky_region-no_compensation", "no-compensation")],
}
# cart_pushing's window with the front pads on region b and the rear ones on a: a sustained force error
# (tests/test_cart_ablations.py)
STRADDLE = (4.5, 10.0)
# the cart-ablation criterion on dcm_error_balance_rms, asserted in tests/test_cart_ablations.py
BALANCE_RATIO_OFF, BALANCE_RATIO_BOTH = 2.0, 3.0


def scenario_of(label: str) -> str:
    return label.split("-")[0]


# ---------------------------------------------------------------------------------------------------- running
def lomanip_command() -> list[str]:
    """The ``lomanip`` console script of this interpreter's environment (the CLI is the interface we drive)."""
    exe = Path(sys.executable).with_name("lomanip")
    if exe.exists():
        return [str(exe)]
    found = shutil.which("lomanip")
    if found:
        return [found]
    return [sys.executable, "-c", "import sys; from lomanip.cli import main; sys.exit(main())"]


class Runner:
    """Runs lomanip commands, at most ``jobs`` at a time; stops launching new ones once interrupted."""

    def __init__(self, jobs: int):
        self.cmd = lomanip_command()
        self.jobs = max(1, jobs)
        self.stop = threading.Event()
        self.lock = threading.Lock()
        self.running: set[subprocess.Popen] = set()

    def call(self, name: str, args: list[str]) -> tuple[str, int, str]:
        if self.stop.is_set():
            return name, 130, "not started (interrupted)"
        with self.lock:
            proc = subprocess.Popen([*self.cmd, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            self.running.add(proc)
        try:
            _, err = proc.communicate()
        finally:
            with self.lock:
                self.running.discard(proc)
        return name, proc.returncode, err

    def interrupt(self) -> None:
        self.stop.set()
        with self.lock:
            for proc in self.running:  # a terminal's Ctrl-C reaches them already; a kill -INT of this script does not
                if proc.poll() is None:
                    proc.send_signal(signal.SIGINT)

    def run_all(self, tasks: list[tuple[str, list[str]]]) -> dict[str, int]:
        """Run (name, args) tasks; returns each name's exit code. KeyboardInterrupt: the running ones are stopped
        (each writes its log so far), the rest are not started, and KeyboardInterrupt is raised again."""
        codes = {}
        ex = ThreadPoolExecutor(self.jobs)
        futures = [ex.submit(self.call, name, args) for name, args in tasks]
        try:
            for fut in futures:
                name, code, err = fut.result()
                codes[name] = code
                # lomanip run: 0 the robot stood, 3 it fell (both wrote their outputs)
                status = {0: "done", 3: "done (fell)", 130: "interrupted"}.get(code, f"FAILED (exit {code})")
                print(f"{status}: {name}", file=sys.stderr, flush=True)
                if code not in (0, 3, 130):
                    print(err.rstrip(), file=sys.stderr, flush=True)
        except KeyboardInterrupt:
            self.interrupt()
            ex.shutdown(wait=True, cancel_futures=True)
            raise
        ex.shutdown(wait=True)
        return codes


def run_tasks(labels: list[str], out: Path) -> list[tuple[str, list[str]]]:
    tasks = []
    for label in labels:
        if label == PLAN:
            tasks.append((label, ["plan", PLAN, "--out", str(out / PLAN)]))
            continue
        sets = [x for s in SWITCHES[label] for x in ("--set", s)]
        tasks.append((label, ["run", scenario_of(label), "--out", str(out / label), "--quiet", *sets]))
    return tasks


def compare_tasks(out: Path, fresh: set[str]) -> list[tuple[str, list[str]]]:
    """The overlays whose runs all have a log, and one of which ran now (or --from-runs: all of them)."""
    tasks = []
    for name, runs in COMPARES.items():
        labels = [label for label, _ in runs]
        if all((out / label / "log.npz").exists() for label in labels) and fresh & set(labels):
            tasks.append((name, ["compare", *(str(out / label) for label in labels),
                                 "--labels", ",".join(legend for _, legend in runs), "--out", str(out / name)]))
    return tasks


# ---------------------------------------------------------------------------------------------------- results
def load_results(out: Path, labels: list[str]) -> tuple[dict, dict, list[str]]:
    """Metrics and configs of the labels with a complete run in OUT; and the labels without one."""
    results, configs, missing = {}, {}, []
    for label in labels:
        try:
            m = json.loads((out / label / "metrics.json").read_text())
        except (OSError, ValueError):
            missing.append(label)
            continue
        if m.get("interrupted"):
            missing.append(label)
            continue
        results[label] = m
        configs[label] = load_config(out / label / "config.yaml")
    return results, configs, missing


def load_config(path: Path) -> dict:
    try:
        return yaml_load(filename=str(path))
    except Exception:  # the config only feeds descriptions and a few scenario values into the prose
        return {}


def straddle_response(out: Path, label: str) -> dict | None:
    """lomanip.metrics.force_error_response over STRADDLE, from the run's log (None when it cannot be computed)."""
    try:
        return force_error_response(Log.load(out / label), *STRADDLE)
    except Exception:
        return None


# ---------------------------------------------------------------------------------------------------- formatting
def fmt(v, digits: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float) and v != v:
        return "-"
    return f"{v:.{digits}g}"


def fell_cell(m: dict) -> str:
    return f"**yes ({m['fall_time']:.2f} s)**" if m["fell"] else "no"


def cut_by_fall(m: dict, window: dict) -> bool:
    """Whether a metrics window ends where the run fell (a window is clipped to the log, which ends at the fall)."""
    return bool(m["fell"]) and window["end"] >= m["fall_time"] - 0.05


def switches_cell(label: str) -> str:
    sets = SWITCHES.get(label, [])
    return " ".join(f"`{s}`" for s in sets) if sets else "(full method)"


def falls_or_stands(m: dict) -> str:
    return f"falls at {m['fall_time']:.2f} s" if m["fell"] else "does not fall"


def ratio(a: float, b: float) -> float:
    return a / b if b else float("nan")


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def humanoid_table(results: dict, labels: list[str]) -> str:
    rows = []
    for label in labels:
        m = results[label]
        rows.append([f"`{label}`", fell_cell(m), fmt(m["max_base_tilt_deg"], 3), fmt(m["zmp_in_support_ratio"], 4),
                     fmt(m["dcm_error_rms"], 3), fmt(m["zmp_error_rms"], 3), fmt(m["foot_slip_m"], 2),
                     f"{fmt(m['final_base_error_m'], 2)} / {fmt(m['final_base_yaw_error_deg'], 2)}"])
    return table(["run", "fell", "max base tilt [deg]", "ZMP in support", "DCM err RMS [m]", "ZMP err RMS [m]",
                  "foot slip [m]", "final base err [m] / yaw [deg]"], rows)


def test_case_1_table(results: dict, labels: list[str]) -> str:
    rows = []
    for label in labels:
        m = results[label]
        ph = m.get("force_phases") or {}
        force, ramp = ph.get("force") or {}, ph.get("ramp") or {}
        rows.append([f"`{label}`", switches_cell(label), fell_cell(m), fmt(force.get("zmp_x_rms_dev"), 3),
                     fmt(ramp.get("zmp_x_peak_dev"), 3),
                     f"{fmt(force.get('com_offset_x'), 3)} ({fmt(force.get('expected_com_offset_x'), 3)})"])
    return table(["run", "switches", "fell", "ZMP x dev RMS, force phase [m]", "peak ZMP x dev in the ramp [m]",
                  "CoM offset x [m] (expected -gamma_x)"], rows)


def force_phase_table(results: dict, labels: list[str]) -> str:
    rows = []
    for label in labels:
        m = results[label]
        for name, p in (m.get("force_phases") or {}).items():
            if not p:  # the run fell before this phase
                continue
            rows.append([f"`{label}`", switches_cell(label), fell_cell(m), name, fmt(p.get("kappa_ref"), 3),
                         fmt(p.get("zmp_y_rms_dev"), 3), fmt(p.get("com_sway_y_amp"), 3)])
    return table(["run", "switches", "fell", "phase", "kappa", "ZMP y dev RMS [m]", "lateral CoM sway amplitude [m]"],
                 rows)


def disturbance_table(results: dict, labels: list[str]) -> str:
    rows = []
    for label in labels:
        m = results[label]
        compensated = "st.force_error_compensation=false" not in SWITCHES.get(label, [])
        for name, p in (m.get("disturbance_windows") or {}).items():
            if not p:
                continue
            period = name
            if cut_by_fall(m, p):
                period += f" ({p['start']:g}-{m['fall_time']:.2f} s: **falls at {m['fall_time']:.2f} s**)"
            shares = [fmt(p["gamma_L_share"], 2), fmt(p["gamma_H_share"], 2)] if compensated else ["-", "-"]
            rows.append([f"`{label}`", switches_cell(label), period, fmt(p["com_err_rms"], 3),
                         fmt(p["zmp_err_rms"], 3), fmt(p["dcm_err_rms"], 3), *shares])
    return table(["run", "switches", "period", "CoM err RMS [m]", "ZMP err RMS [m]", "DCM err RMS [m]",
                  "gamma_bar_L share", "gamma_bar_H share"], rows)


def cart_table(results: dict, labels: list[str]) -> str:
    rows = []
    for label in labels:
        m = results[label]
        if m["fell"]:  # metrics over a fall say nothing about pushing
            rows.append([f"`{label}`", switches_cell(label), fell_cell(m)] + ["-"] * 8)
            continue
        rows.append([f"`{label}`", switches_cell(label), fell_cell(m), fmt(m["max_base_tilt_deg"], 3),
                     fmt(m["object_final_error_m"], 2), fmt(m["object_max_tilt_deg"], 2), fmt(m["hand_force_err_rms"], 3),
                     fmt(m["dcm_error_rms"], 3), fmt(m["dcm_error_st_rms"], 3), fmt(m["dcm_error_balance_rms"], 3),
                     fmt(m["zmp_error_rms"], 3)])
    return table(["run", "switches", "fell", "base tilt [deg]", "cart final err [m]", "cart tilt [deg]",
                  "hand force err RMS [N]", "DCM err RMS vs PG [m]", "vs ST target [m]", "vs balance [m]",
                  "ZMP err RMS [m]"], rows)


def expected_friction(cfg: dict):
    """The object-floor friction a scenario's controller expects (None when the config does not say)."""
    return ((cfg.get("object") or {}).get("expected") or {}).get("friction")


def friction_cell(cfg: dict, name: str, mean: float) -> str:
    """A region's effective friction, with its changes from the scenario's config when it has any."""
    floor = cfg.get("floor") or {}
    region = next((r for r in floor.get("regions") or [] if r.get("name") == name), None)
    changes = [c for c in floor.get("friction_changes") or [] if c.get("region") == name]
    if region is None or not changes:
        return f"{mean:.2f}"
    steps = " -> ".join([f"{region['friction']:.2f}"] + [f"{c['friction']:.2f} at {c['time']:g} s" for c in changes])
    return f"{steps} (mean {mean:.2f})"


def region_table(results: dict, configs: dict, labels: list[str]) -> str:
    rows = []
    for label in labels:
        m = results[label]
        for name, r in (m.get("regions") or {}).items():
            rows.append([f"`{label}`", name, friction_cell(configs.get(label, {}), name, r["friction"]),
                         fmt(r["duration"], 3), fmt(r["push_mean"], 3), fmt(r["expected_push"], 3),
                         f"{100 * r['push_rel_error']:+.1f} %"])
    return table(["run", "region", "mu", "sliding time [s]", "measured push [N]", "mu N + m a [N]", "error"], rows)


# ---------------------------------------------------------------------------------------------------- sections
def labels_of(groups: list[str]) -> list[str]:
    return [label for g in groups for label, _ in GROUPS[g]]


def descriptions(configs: dict, labels: list[str]) -> str:
    lines = [f"- `{label}`: {configs[label]['description']}" for label in labels
             if "-" not in label and configs.get(label, {}).get("description")]
    return "\n".join(lines)


def figures(names: list[str]) -> str:
    return "\n\n".join(f"![{Path(n).stem}]({n})" for n in names)


class Section:
    def __init__(self, title, anchor, groups, intro, tables, prose=None, figs=()):
        self.title, self.anchor, self.groups = title, anchor, groups
        self.intro, self.tables, self.prose, self.figs = intro, tables, prose, list(figs)

    def labels(self) -> list[str]:
        return labels_of(self.groups)

    def tables_md(self, results, configs) -> str:
        labels = [label for label in self.labels() if label in results]
        return "\n\n".join(t(results, configs, labels) for t in self.tables) if labels else ""

    def markdown(self, results, configs, ctx) -> str:
        parts = [f"## {self.title}", self.intro, descriptions(configs, self.labels())]
        if self.prose is not None:
            parts.append(self.prose(results, configs, ctx))
        parts += [self.tables_md(results, configs), figures(self.figs)]
        return "\n\n".join(p for p in parts if p)


def humanoid_prose(r, c, ctx) -> str:
    labels = labels_of(["stand", "step_in_place", "walk"])
    fallen = [f"`{label}`" for label in labels if r[label]["fell"]]
    head = "None of the three falls" if not fallen else f"{', '.join(fallen)} fell"
    return (f"{head}. Stepping in place the DCM stays {1000 * r['step_in_place']['dcm_error_rms']:.1f} mm RMS from the "
            f"PG's xi^d and walking {1000 * r['walk']['dcm_error_rms']:.1f} mm; the measured ZMP is inside the support "
            f"polygon on {100 * min(r[label]['zmp_in_support_ratio'] for label in labels):.1f} % of the ticks or more.")


def test_case_1_prose(r, c, ctx) -> str:
    full, ign, conv = r["test_case_1"], r["test_case_1-pg_ignores_hands"], r["test_case_1-conventional"]
    f, f_ramp = full["force_phases"]["force"], full["force_phases"]["ramp"]
    i_ramp = ign["force_phases"]["ramp"]
    return (f"The full method's CoM leans {100 * f['com_offset_x']:.1f} cm into the push "
            f"({100 * (f['com_offset_x'] / f['expected_com_offset_x'] - 1):+.1f} % from -gamma_x) and its ZMP stays "
            f"{1000 * f['zmp_x_rms_dev']:.1f} mm RMS from the reference foot ZMP over the force phase. With the PG "
            f"ignoring the hand wrenches the ZMP's peak deviation in the ramp is "
            f"{ratio(i_ramp['zmp_x_peak_dev'], f_ramp['zmp_x_peak_dev']):.0f}x the full method's; the conventional "
            f"stack {falls_or_stands(conv)}.")


def test_case_2_prose(r, c, ctx) -> str:
    full, k1 = r["test_case_2"], r["test_case_2-kappa_one"]
    up, down = full["force_phases"]["up"], full["force_phases"]["down"]
    k1_up = k1["force_phases"].get("up") or {}
    text = (f"With kappa the lateral sway grows from {100 * up['com_sway_y_amp']:.1f} cm (hands pulled up, kappa "
            f"{up['kappa_ref']:.2f}) to {100 * down['com_sway_y_amp']:.1f} cm (pushed down, kappa "
            f"{down['kappa_ref']:.2f}): a ratio of {ratio(down['com_sway_y_amp'], up['com_sway_y_amp']):.2f} against "
            f"kappa_down / kappa_up = {ratio(down['kappa_ref'], up['kappa_ref']):.2f}.")
    if k1_up:
        text += (f" With kappa forced to 1 the lateral ZMP deviation in the upward phase is "
                 f"{ratio(k1_up['zmp_y_rms_dev'], up['zmp_y_rms_dev']):.0f}x the full method's and the robot "
                 f"{falls_or_stands(k1)}.")
    return text


def test_case_3_prose(r, c, ctx) -> str:
    on, off = r["test_case_3"], r["test_case_3-no_compensation"]
    win = {n: p for n, p in on["disturbance_windows"].items() if p}
    slow = max(win, key=lambda n: win[n]["period"])
    fast = min(win, key=lambda n: win[n]["period"])
    text = (f"The split behaves as Fig. 10: the slowest disturbance goes mostly to the CoM strategy (gamma_bar_L "
            f"carries {100 * win[slow]['gamma_L_share']:.0f} % of gamma_bar at {win[slow]['period']:g} s), the fastest "
            f"mostly to the ZMP strategy (gamma_bar_H {100 * win[fast]['gamma_H_share']:.0f} % at "
            f"{win[fast]['period']:g} s). Without compensation the robot {falls_or_stands(off)}")
    done = [n for n, p in (off.get("disturbance_windows") or {}).items()
            if p and n in win and not cut_by_fall(off, p)]
    if done:
        parts = [f"{ratio(off['disturbance_windows'][n]['com_err_rms'], win[n]['com_err_rms']):.1f}x at "
                 f"{win[n]['period']:g} s" for n in done]
        text += f"; over the periods it completes, its CoM error is {', '.join(parts)} the full method's"
    return text + "."


def cart_prose(r, c, ctx) -> str:
    exp = expected_friction(c.get("cart_pushing", {}))
    full, off, both = r["cart_pushing"], r["cart_pushing-no_compensation"], r["cart_pushing-both_off"]
    sticky_off = r["cart_pushing_sticky_region-no_compensation"]
    b_off = ratio(off["dcm_error_balance_rms"], full["dcm_error_balance_rms"])
    b_both = ratio(both["dcm_error_balance_rms"], full["dcm_error_balance_rms"])
    p_off = ratio(off["dcm_error_rms"], full["dcm_error_rms"])
    p_both = ratio(both["dcm_error_rms"], full["dcm_error_rms"])
    resp = ctx.get("straddle")
    if resp and resp.get("zmp_overshoot") == resp.get("zmp_overshoot"):
        zmp = (f"goes {resp['zmp_overshoot']:.2f}x as far as its command (over {STRADDLE[0]:g}-{STRADDLE[1]:g} s, front "
               f"pads on region b, without compensation; `lomanip.metrics.force_error_response`)")
    else:
        zmp = "goes further than its command (`lomanip.metrics.force_error_response`)"
    fallen = [f"`{label}`" for label in labels_of(["cart_pushing", "cart_pushing_turn", "cart_pushing_high_friction",
                                                    "cart_pushing_friction_change"]) if r[label]["fell"]]
    worst = max(r[label]["object_final_error_m"] for label in labels_of(["cart_pushing"]) if not r[label]["fell"])
    head = (f"{'No run here falls' if not fallen else ', '.join(fallen) + ' fell'}; the full method and its ablations "
            f"bring the cart to within {1000 * worst:.0f} mm of its plan.")
    if exp is not None:
        head = f"The controller expects friction {exp:.2f} everywhere. " + head
    criterion = (
        f"**The ablation criterion.** The DCM's distance from balance, `dcm_error_balance_rms` (the target (19a) given "
        f"each run's measured force error), is {b_off:.2f}x the full method's without the ST's compensation and "
        f"{b_both:.2f}x with both the PG and the ST blind to the hand wrenches (`tests/test_cart_ablations.py` asserts "
        f">= {BALANCE_RATIO_OFF:g}x and >= {BALANCE_RATIO_BOTH:g}x), and in the sticky region the uncompensated robot "
        f"{falls_or_stands(sticky_off)}. The DCM error against the PG's xi^d (`dcm_error_rms`: {p_off:.2f}x and "
        f"{p_both:.2f}x here) is not the criterion: the CoM strategy moves the DCM off the PG's on purpose, and the "
        f"position-controlled robot's measured ZMP {zmp}, so it stays nearer xi^d than the ST's model (15) predicts.")
    return head + "\n\n" + criterion


def sticky_prose(r, c, ctx) -> str:
    full, off = r["cart_pushing_sticky_region"], r["cart_pushing_sticky_region-no_compensation"]
    exp = expected_friction(c.get("cart_pushing_sticky_region", {}))
    regions = full.get("regions") or {}
    text = f"With compensation the robot {falls_or_stands(full)}"
    if regions:
        name = max(regions, key=lambda n: regions[n]["friction"])
        rb = regions[name]
        text += (f"; in region {name} (friction {rb['friction']:.2f}"
                 f"{f', expected {exp:.2f}' if exp is not None else ''}) its hands push {rb['push_mean']:.0f} N on "
                 f"average (mu N + m a = {rb['expected_push']:.0f} N)")
    text += f". Without compensation it {falls_or_stands(off)}."
    return text


def carry_table(results: dict, labels: list[str]) -> str:
    rows = []
    for label in labels:
        m = results[label]
        if m["fell"]:
            rows.append([f"`{label}`", switches_cell(label), fell_cell(m)] + ["-"] * 7)
            continue
        rows.append([f"`{label}`", switches_cell(label), fell_cell(m), fmt(m["max_base_tilt_deg"], 3),
                     fmt(m.get("object_grasp_error_max_m"), 2), fmt(m.get("object_grasp_error_max_deg"), 2),
                     f"{fmt(m['final_base_error_m'], 2)} / {fmt(m['final_base_yaw_error_deg'], 2)}",
                     fmt(m["dcm_error_rms"], 3), fmt(m["dcm_error_st_rms"], 3), fmt(m.get("zmp_y_rms_dev"), 3)])
    return table(["run", "switches", "fell", "max base tilt [deg]", "box in the grasp, max [m]", "... [deg]",
                  "final base err [m] / yaw [deg]", "DCM err RMS vs PG [m]", "vs ST target [m]",
                  "lateral ZMP dev RMS [m]"], rows)


def carry_prose(r, c, ctx) -> str:
    light, heavy = r["carry_box"], r["carry_box_heavy"]
    k1, ign, walk = r["carry_box_heavy-kappa_one"], r["carry_box_heavy-pg_ignores_hands"], r["walk"]
    kappa = heavy["force_phases"]["walk"]["kappa_ref"]
    worst = max(light["object_grasp_error_max_m"], heavy["object_grasp_error_max_m"])
    text = (f"Carrying the box the robot {falls_or_stands(light)} (5 kg) and {falls_or_stands(heavy)} (15 kg, "
            f"kappa {kappa:.2f}); the box stays within {1000 * worst:.0f} mm of its planned place in the grasp. The DCM "
            f"error against the ST's own target is {1000 * light['dcm_error_st_rms']:.1f} and "
            f"{1000 * heavy['dcm_error_st_rms']:.1f} mm RMS, against {1000 * walk['dcm_error_rms']:.1f} mm walking "
            f"without a box. With the heavy box and kappa forced to 1 in the PG the robot {falls_or_stands(k1)}")
    if not k1["fell"]:
        text += f" (lateral ZMP deviation {ratio(k1['zmp_y_rms_dev'], heavy['zmp_y_rms_dev']):.1f}x)"
    text += (f"; with the PG blind to the box the ST carries its weight as force error alone: the robot "
             f"{falls_or_stands(ign)}, its DCM {ratio(ign['dcm_error_rms'], heavy['dcm_error_rms']):.0f}x as far from "
             f"the PG's and its lateral ZMP deviation {ratio(ign['zmp_y_rms_dev'], heavy['zmp_y_rms_dev']):.1f}x.")
    return text


def uneven_prose(r, c, ctx) -> str:
    full, off = r["cart_pushing_uneven"], r["cart_pushing_uneven-no_compensation"]
    text = (f"The robot {falls_or_stands(full)} (max base tilt {full['max_base_tilt_deg']:.1f} deg) and brings the "
            f"cart to within {100 * full['object_final_error_m']:.1f} cm of its plan. Without compensation it "
            f"{falls_or_stands(off)}")
    if not off["fell"]:
        text += (f" (tilt {off['max_base_tilt_deg']:.1f} deg, the DCM's distance from balance "
                 f"{ratio(off['dcm_error_balance_rms'], full['dcm_error_balance_rms']):.1f}x the full method's)")
    return text + "."


def bobbin_table(results: dict, labels: list[str]) -> str:
    rows = []
    for label in labels:
        m = results[label]
        if m["fell"]:
            rows.append([f"`{label}`", switches_cell(label), fell_cell(m)] + ["-"] * 9)
            continue
        rows.append([f"`{label}`", switches_cell(label), fell_cell(m), fmt(m["max_base_tilt_deg"], 3),
                     f"{fmt(m['object_final_error_m'], 2)} / {fmt(m['object_final_yaw_error_deg'], 2)}",
                     fmt(m.get("rim_slip_straight_m"), 2),
                     f"{fmt(m.get('turn_lateral_force_measured_n'), 3)} ({fmt(m.get('turn_lateral_force_planned_n'), 3)})",
                     fmt(m.get("turn_zmp_in_support_ratio"), 4), fmt(m["zmp_in_support_ratio"], 4),
                     fmt(m["zmp_error_rms"], 3), fmt(m["dcm_error_balance_rms"], 3)])
    return table(["run", "switches", "fell", "max base tilt [deg]", "bobbin final err [m] / yaw [deg]",
                  "rim slip, straight [m]", "sideways force per hand in the turn [N] (planned)",
                  "ZMP in support, turn", "... all run", "ZMP err RMS [m]", "DCM err vs balance [m]"], rows)


def bobbin_prose(r, c, ctx) -> str:
    full, conv = r["bobbin_rolling"], r["bobbin_rolling-conventional"]
    text = (f"The robot {falls_or_stands(full)}; the bobbin rolls the straight part with "
            f"{1000 * full['rim_slip_straight_m']:.1f} mm of rim slip and ends {100 * full['object_final_error_m']:.1f} cm "
            f"and {full['object_final_yaw_error_deg']:.1f} deg from its plan. In the turn the hands push sideways "
            f"{full['turn_lateral_force_measured_n']:.0f} N each where the plan asks "
            f"{full['turn_lateral_force_planned_n']:.0f} N, and the ZMP stays in the support "
            f"{100 * full['turn_zmp_in_support_ratio']:.2f} % of the turn. With the PG blind to the hand wrenches and "
            f"no compensation the robot {falls_or_stands(conv)}")
    if not conv["fell"]:
        text += (f", but its ZMP is in the support only {100 * conv['zmp_in_support_ratio']:.1f} % of the run "
                 f"({100 * conv['turn_zmp_in_support_ratio']:.1f} % of the turn), its ZMP error is "
                 f"{ratio(conv['zmp_error_rms'], full['zmp_error_rms']):.1f}x, its base tilt "
                 f"{ratio(conv['max_base_tilt_deg'], full['max_base_tilt_deg']):.1f}x and its DCM's distance from "
                 f"balance {ratio(conv['dcm_error_balance_rms'], full['dcm_error_balance_rms']):.1f}x the full method's")
    return text + "."


def _t(fn):
    return lambda results, configs, labels: fn(results, labels)


SECTIONS = [
    Section("Standing, stepping in place, walking", "standing-stepping-in-place-walking",
            ["stand", "step_in_place", "walk"],
            "The humanoid loop with no hand wrenches: the PG, the ST, the wrench QP, foot damping and the IK on the "
            "simulated JVRC-1. Look at the DCM error against the PG's xi^d and at the share of ticks with the measured "
            "ZMP in the support polygon. `tests/test_humanoid.py` asserts the bounds.",
            [_t(humanoid_table)], humanoid_prose, ["step_in_place-overview.png", "walk-overview.png"]),
    Section("Test case 1: hands pushed backward", "test-case-1-hands-pushed-backward", ["test_case_1"],
            "The paper's Figs. 6-7: stepping in place while each hand is pushed backward by a planned force, ramped "
            "in. The PG leans the CoM into the push by -gamma_x and the ZMP should stay on the reference foot ZMP. "
            "Ablations: the PG ignoring the hand wrenches, and the conventional stack (the PG ignoring them and the "
            "ST not compensating). `tests/test_case_1.py` asserts the acceptance numbers.",
            [_t(test_case_1_table)], test_case_1_prose, ["test_case_1-overview.png"]),
    Section("Test case 2: hands pulled up, then pushed down", "test-case-2-hands-pulled-up-then-pushed-down",
            ["test_case_2"],
            "The paper's Figs. 8-9: planned vertical hand forces, first pulling the hands up (ZMP scale kappa < 1), then "
            "pushing them down (kappa > 1). The lateral CoM sway should scale with kappa. Ablation: `pg.kappa=one`, "
            "the conventional ZMP-offset PG. `tests/test_case_2.py` asserts the ratio and the ablation.",
            [_t(force_phase_table)], test_case_2_prose, ["test_case_2-overview.png"]),
    Section("Test case 3: unplanned sinusoidal forces", "test-case-3-unplanned-sinusoidal-forces", ["test_case_3"],
            "The paper's Fig. 10: test case 1's planned push plus an unplanned sinusoidal force per hand, which reaches "
            "the controller only through the wrist F/T sensors. The ST splits the force error (17): its slow part "
            "goes to the CoM strategy (gamma_bar_L), its fast part to the ZMP strategy (gamma_bar_H). Errors are in x "
            "against the PG, per disturbance period. Ablation: no compensation. `tests/test_case_3.py` asserts the "
            "split and the ablation.",
            [_t(disturbance_table)], test_case_3_prose, ["test_case_3-gamma_split.png", "test_case_3-overview.png"]),
    Section("Cart pushing", "cart-pushing",
            ["cart_pushing", "cart_pushing_turn", "cart_pushing_high_friction", "cart_pushing_friction_change"],
            "The main job: JVRC-1 pushes the cart (`models/cart.yaml`) along its planned trajectory over floor regions "
            "whose friction may differ from the one the controller expects. The planned hand forces come from the "
            "expected friction, so where the floor is stickier or slipperier the measured hand forces leave the plan "
            "and the ST's force-error compensation absorbs the difference. Look at the DCM's distance from balance "
            "(`vs balance`, see [Metrics](design.md#metrics)) across the ablations, and at the sensor-chain check: in "
            "each region, over the time the cart slides with all its pads on it, the mean push the wrist sensors "
            "measure against the cart's own dynamics mu N + m a. `tests/test_cart_pushing.py` and "
            "`tests/test_cart_ablations.py` assert the bounds.",
            [_t(cart_table), region_table], cart_prose,
            ["cart_pushing-object.png", "cart_pushing-compare.png", "cart_pushing_turn-object.png",
             "cart_pushing_friction_change-object.png"]),
    Section("Carrying a box", "carrying-a-box", ["carry_box", "walk"],
            "JVRC-1 carries a box (`models/box.yaml`, a free body held by both grippers from the start) 0.3 m in front "
            "at chest height while it walks 2 m and turns 90 deg: `walk`'s footsteps with the box's pose in the plan's "
            "walking frame. The planned hand wrenches are the box's weight and inertial force, so kappa = 1 + m / M "
            "while it is carried. Ablations on the 15 kg box: kappa forced to 1 in the PG, and the PG blind to the "
            "box. `tests/test_carry_box.py` asserts the bounds.",
            [_t(carry_table)], carry_prose, ["carry_box_heavy-object.png"]),
    Section("Pushing over an uneven floor", "pushing-over-an-uneven-floor", ["cart_pushing_uneven"],
            "The paper's Fig. 13B: the main cart job over a floor the controller does not know (`floor.terrain`, in "
            "the plant only): a 1.5 cm step under the left foot's path, then a 2.5 deg bump up and down under the "
            "robot and the cart, while the PG and the ST plan on flat ground. Ablation: no compensation. "
            "`tests/test_terrain.py` asserts the bounds, and that a foot on a 2 cm step measures its centre of "
            "pressure where the plant's contacts put it.",
            [_t(cart_table)], uneven_prose, ["cart_pushing_uneven-object.png"]),
    Section("Rolling a bobbin", "rolling-a-bobbin", ["bobbin_rolling"],
            "The paper's Fig. 11: a large bobbin (`models/bobbin.yaml`: 60 kg, flanges 1.1 m across and 0.5 m apart) "
            "standing on its flange rims is rolled straight, then turned in place while the robot steps sideways "
            "around it. The hands hold a yoke that turns on the bobbin's axle, so the rims roll under the hands. "
            "Rolling straight takes little force (no rolling resistance, the inertia only); turning slides the rims, "
            "which takes mu M g w / 2 of yaw torque, from sideways hand forces. Ablation: the conventional stack. "
            "`tests/test_bobbin.py` asserts the bounds and checks the bobbin's model alone.",
            [_t(bobbin_table)], bobbin_prose, ["bobbin_rolling-object.png", "bobbin_rolling-overview.png"]),
    Section("A larger force error: the sticky region", "a-larger-force-error-the-sticky-region",
            ["cart_pushing_sticky_region"],
            "`cart_pushing` with a middle region far stickier than expected, so that the hands push several times the "
            "planned force there. `tests/test_cart_sticky_region.py` asserts that the full method stands, that the "
            "measured push matches the cart's dynamics, and that without compensation the robot falls while its hands "
            "meet the sticky region.",
            [_t(cart_table), region_table], sticky_prose, ["cart_pushing_sticky_region-compare.png"]),
]


def results_markdown(results: dict, configs: dict, ctx: dict) -> str:
    toc = "\n".join(f"- [{s.title}](#{s.anchor})" for s in SECTIONS)
    head = ("# Results\n\n"
            "_Generated by `python scripts/report.py`; do not edit this file: change `scripts/report.py` and "
            "regenerate it._\n\n"
            "Each run is `lomanip run SCENARIO [--set ...]`, the ablation switches in the `switches` column. Lengths "
            "in m, angles in deg. A run that fell is measured up to its fall. What the metrics mean: [design notes, Metrics](design.md#metrics).\n\n" + toc)
    return "\n\n".join([head] + [s.markdown(results, configs, ctx) for s in SECTIONS]) + "\n"


# ---------------------------------------------------------------------------------------------------- main
def copy_figures(out: Path, docs: Path, fresh: set[str]) -> list[str]:
    copied = []
    docs.mkdir(parents=True, exist_ok=True)
    for name, (label, file) in RUN_FIGURES.items():
        src = out / label / file
        if label in fresh and src.exists():
            shutil.copy(src, docs / name)
            copied.append(name)
    for name, runs in COMPARES.items():
        src = out / name
        if fresh & {label for label, _ in runs} and src.exists():
            shutil.copy(src, docs / name)
            copied.append(name)
    return copied


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", help="comma-separated groups of " + ", ".join([*GROUPS, PLAN]))
    ap.add_argument("--out", default="runs/report", help="the report directory (default runs/report)")
    ap.add_argument("--from-runs", metavar="DIR", help="simulate nothing: use DIR/<label>/metrics.json of an earlier report")
    ap.add_argument("--docs", default="docs", help="where results.md and the figures go (default docs)")
    ap.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    args = ap.parse_args(argv)
    groups = [g.strip() for g in args.only.split(",")] if args.only else [*GROUPS, PLAN]
    unknown = [g for g in groups if g not in GROUPS and g != PLAN]
    if unknown:
        ap.error(f"--only: unknown group(s) {unknown}; the groups are {[*GROUPS, PLAN]}")
    out = Path(args.from_runs or args.out).resolve()
    docs = Path(args.docs)
    selected = [label for g in groups for label in ([PLAN] if g == PLAN else labels_of([g]))]
    runner = Runner(args.jobs)
    status = 0
    failed: set[str] = set()  # ran now and failed: an older run left in OUT must not stand in for it
    if args.from_runs:
        if not out.is_dir():
            ap.error(f"--from-runs: {out} is not a directory")
        fresh = set(selected)
    else:
        out.mkdir(parents=True, exist_ok=True)
        try:
            codes = runner.run_all(run_tasks(selected, out))
        except KeyboardInterrupt:
            print("report: interrupted; docs/ and results.md not written", file=sys.stderr)
            return 130
        fresh = {label for label, code in codes.items() if code in (0, 3)}
        failed = set(selected) - fresh
        if failed:
            status = 1
    try:
        codes = runner.run_all(compare_tasks(out, fresh))
    except KeyboardInterrupt:
        print("report: interrupted; docs/ and results.md not written", file=sys.stderr)
        return 130
    if any(code != 0 for code in codes.values()):
        status = 1

    all_labels = labels_of(list(GROUPS))
    results, configs, missing = load_results(out, [label for label in all_labels if label not in failed])
    missing += [label for label in all_labels if label in failed]
    shown = [s for s in SECTIONS if set(s.groups) & set(groups)]
    text = "\n\n".join(f"## {s.title}\n\n{s.tables_md(results, configs)}" for s in shown)
    print(text)
    (out / "tables.md").write_text("\n\n".join(f"## {s.title}\n\n{s.tables_md(results, configs)}"
                                               for s in SECTIONS) + "\n")
    (out / "metrics.json").write_text(json.dumps(results, indent=2) + "\n")
    copied = copy_figures(out, docs, fresh)
    print(f"report: copied {len(copied)} figures to {docs}", file=sys.stderr)
    if missing:
        todo = [g for g in GROUPS if any(label in missing for label, _ in GROUPS[g])]
        print(f"report: {docs / 'results.md'} not rewritten: {out} has no complete run of {len(missing)} run(s), in "
              f"the group(s) {', '.join(todo)}; run them with: python scripts/report.py --only {','.join(todo)} "
              f"--out {out}", file=sys.stderr)
        return status
    ctx = {"straddle": straddle_response(out, "cart_pushing-no_compensation")}
    (docs / "results.md").write_text(results_markdown(results, configs, ctx))
    print(f"report: wrote {docs / 'results.md'}", file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
