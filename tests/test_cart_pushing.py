"""Cart pushing in closed loop: the three scenarios and the unexpected-friction variant."""

import json

import numpy as np
import pytest

from lomanip.cli import main
from lomanip.logs import Log

pytestmark = pytest.mark.slow
SCENARIOS = ("cart_pushing", "cart_pushing_turn", "cart_pushing_high_friction", "cart_pushing_friction_change")
MAIN_JOB_FILES = ("log.npz", "config.yaml", "metrics.json", "overview.png", "object.png")


@pytest.fixture(scope="module")
def main_job(tmp_path_factory):
    """The main job as a new user runs it: ``lomanip run cart_pushing`` (here into a temporary directory)."""
    out = tmp_path_factory.mktemp("cart_pushing")
    assert main(["run", "cart_pushing", "--out", str(out), "--quiet"]) == 0
    return out


@pytest.fixture(scope="module")
def runs(main_job, scenario_run):
    out = {name: scenario_run(name) for name in SCENARIOS if name != "cart_pushing"}
    out["cart_pushing"] = (Log.load(main_job), json.loads((main_job / "metrics.json").read_text()))
    return out


def test_the_main_job_writes_its_log_config_metrics_and_figures(main_job):
    for name in MAIN_JOB_FILES:
        assert (main_job / name).stat().st_size > 1000, name
    log = Log.load(main_job)
    assert log.time[-1] == pytest.approx(23.0, abs=0.01)  # the whole scenario, no fall
    assert "object.pose" in log and "est.hand_wrenches" in log


@pytest.mark.parametrize("name", SCENARIOS)
def test_pushes_the_cart_along_its_plan_without_falling(runs, name):
    m = runs[name][1]
    assert not m["fell"], m["fall_reason"]
    assert m["max_base_tilt_deg"] <= 5.0
    assert m["object_max_tilt_deg"] <= 5.0
    assert m["object_final_error_m"] <= 0.05
    assert m["zmp_in_support_ratio"] >= 0.99
    assert m["foot_slip_m"] <= 0.01


@pytest.mark.parametrize("name", SCENARIOS)
def test_measured_pushing_force_follows_the_floor_friction(runs, name):
    """In each region (all pads on it, cart sliding) the mean push the wrist sensors measure is the cart's own
    dynamics mu N + m a within 15 %: the sensor chain is physically right."""
    regions = runs[name][1]["regions"]
    assert regions, "the cart never slid with all its pads on one region"
    for region, r in regions.items():
        assert r["duration"] >= 0.5, region
        assert abs(r["push_rel_error"]) <= 0.15, (region, r)


def test_push_tracks_the_friction_of_each_region(runs):
    """cart_pushing crosses 0.10, 0.25, 0.05: the measured push is ordered like the friction, and the expected
    force (0.10) is what the PG planned, so the force error changes sign between regions b and c."""
    r = runs["cart_pushing"][1]["regions"]
    assert r["b"]["push_mean"] > 2.0 * r["a"]["push_mean"] > 3.0 * r["c"]["push_mean"]
    log = runs["cart_pushing"][0]
    planned = -(log["ref.left_hand_wrench"][:, 3] + log["ref.right_hand_wrench"][:, 3])
    assert planned.max() == pytest.approx(0.10 * 10.0 * 9.80665, rel=1e-6)


def test_friction_change_at_run_time_reaches_the_hands(runs):
    log, m = runs["cart_pushing_friction_change"]
    hands = log["est.hand_wrenches"].reshape(-1, 2, 9)
    push = -hands[:, :, 6].sum(axis=1)
    before = push[(log.time > 6.0) & (log.time < 10.0)].mean()
    after = push[(log.time > 11.0) & (log.time < 16.0)].mean()
    assert after / before == pytest.approx(3.0, rel=0.15)
    assert np.isfinite(m["hand_force_err_rms"]) and m["hand_force_err_rms"] > 5.0


def test_a_heavier_cart_on_a_stickier_floor_set_by_command_line_overrides(scenario_run):
    """20 kg (planned with too) on an actual 0.15 everywhere while the controller still expects 0.10: the robot
    stands and brings the cart to its plan, and the wrist sensors measure the actual friction's push."""
    _, m = scenario_run("cart_pushing", "object.actual.mass=20", "object.actual.friction=0.15")
    assert not m["fell"]
    assert m["object_final_error_m"] <= 0.05
    for name, region in m["regions"].items():
        assert region["friction"] == pytest.approx(0.15)
        assert region["push_mean"] == pytest.approx(region["expected_push"], rel=0.05), name
        assert region["push_mean"] >= 1.3 * 0.10 * 20.0 * 9.80665, name  # well above what the plan expects
