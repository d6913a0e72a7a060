"""Carrying a box while walking 2 m and turning 90 deg: the box (5 kg, and 15 kg where kappa is about 1.24) stays in
the grasp, the robot keeps its balance and ends where it planned; with the heavy box the ext-ZMP's scale matters."""

import numpy as np
import pytest

pytestmark = pytest.mark.slow
BOXES = ("carry_box", "carry_box_heavy")


@pytest.fixture(scope="module")
def runs(scenario_run):
    out = {name: scenario_run(name) for name in BOXES}
    out["walk"] = scenario_run("walk")
    out["kappa_one"] = scenario_run("carry_box_heavy", "pg.kappa=one")
    return out


@pytest.mark.parametrize("name", BOXES)
def test_carries_the_box_without_falling_and_ends_on_the_plan(runs, name):
    log, m = runs[name]
    assert not m["fell"] and log.time[-1] == pytest.approx(23.0, abs=0.01)
    assert m["object_grasp_error_max_m"] <= 0.03  # the box relative to the hands, all run
    assert m["object_grasp_error_max_deg"] <= 5.0
    assert m["final_base_error_m"] <= 0.05 and m["final_base_yaw_error_deg"] <= 5.0
    assert m["zmp_in_support_ratio"] >= 0.99
    # against the ST's own target (19a), which the CoM strategy moves on purpose; walk's DCM error without a box
    assert m["dcm_error_st_rms"] <= 1.5 * runs["walk"][1]["dcm_error_rms"], (m["dcm_error_st_rms"], m["dcm_error_rms"])


def test_the_planned_wrenches_are_the_boxs_weight_and_kappa_grows_with_it(runs):
    for name, mass in (("carry_box", 5.0), ("carry_box_heavy", 15.0)):
        log, m = runs[name]
        fz = log["ref.left_hand_wrench"][:, 5] + log["ref.right_hand_wrench"][:, 5]
        standing = log.time < 0.9  # before the first step: the box at rest
        assert np.mean(fz[standing]) == pytest.approx(-mass * 9.80665, rel=1e-3)
        assert m["force_phases"]["walk"]["kappa_ref"] == pytest.approx(1.0 + mass / 62.4, rel=0.01)
        # the measured hand forces carry the box: within 10 % of its weight on average
        measured = log["est.hand_wrenches"].reshape(-1, 2, 9)[:, :, 8].sum(axis=1)
        assert np.mean(measured[log.time > 1.0]) == pytest.approx(-mass * 9.80665, rel=0.10)


def test_with_the_heavy_box_the_zmp_scale_matters(runs):
    """kappa forced to 1 in the PG (the conventional ZMP-offset PG): the lateral ZMP leaves the reference by at least
    1.5x the full method's, or the robot falls."""
    full, k1 = runs["carry_box_heavy"][1], runs["kappa_one"][1]
    assert k1["fell"] or k1["zmp_y_rms_dev"] >= 1.5 * full["zmp_y_rms_dev"], (k1["zmp_y_rms_dev"], full["zmp_y_rms_dev"])

