"""Test case 2 (the paper's Figs. 8-9): the hands pulled up by 120 N each, then pushed down by 120 N each."""

import pytest


pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs(scenario_run):
    return {"full": scenario_run("test_case_2"), "kappa_one": scenario_run("test_case_2", "pg.kappa=one")}


def test_full_method_does_not_fall(runs):
    assert not runs["full"][1]["fell"]


def test_lateral_sway_scales_with_kappa(runs):
    phases = runs["full"][1]["force_phases"]
    up, down = phases["up"], phases["down"]
    assert up["kappa_ref"] < 1.0 < down["kappa_ref"]
    ratio = down["com_sway_y_amp"] / up["com_sway_y_amp"]
    assert ratio == pytest.approx(down["kappa_ref"] / up["kappa_ref"], rel=0.15)


def test_kappa_forced_to_one_doubles_the_lateral_zmp_deviation(runs):
    full = runs["full"][1]["force_phases"]["up"]["zmp_y_rms_dev"]
    k1 = runs["kappa_one"][1]["force_phases"]["up"]["zmp_y_rms_dev"]
    assert k1 >= 2.0 * full
