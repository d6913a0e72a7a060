"""Test case 1 (the paper's Figs. 6-7): 30 N per hand pushing the robot backward while stepping in place."""

import pytest


pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs(scenario_run):
    return {
        "full": scenario_run("test_case_1"),
        "ignore": scenario_run("test_case_1", "pg.hand_wrenches=ignore"),
        "conventional": scenario_run("test_case_1", "pg.hand_wrenches=ignore", "st.force_error_compensation=false"),
    }


def test_full_method_does_not_fall_and_leans_by_minus_gamma(runs):
    _, m = runs["full"]
    assert not m["fell"]
    assert m["com_offset_x"] == pytest.approx(m["expected_com_offset_x"], rel=0.10)


def test_full_method_keeps_the_zmp_on_the_reference(runs):
    _, m = runs["full"]
    assert m["zmp_x_rms_dev"] <= 0.01


def test_pg_ignoring_hand_wrenches_lets_the_zmp_deviate_during_the_ramp(runs):
    full = runs["full"][1]["force_phases"]["ramp"]["zmp_x_peak_dev"]
    ignore = runs["ignore"][1]["force_phases"]["ramp"]["zmp_x_peak_dev"]
    assert ignore >= 1.5 * full


def test_conventional_stack_falls_or_deviates_3x(runs):
    _, m = runs["conventional"]
    assert m["fell"] or m["zmp_x_rms_dev"] >= 3.0 * runs["full"][1]["zmp_x_rms_dev"]


def sideways(sign: str) -> list[str]:
    level = f"[{{time: 1.0, ramp: 1.0, force: [0.0, {sign}30.0, 0.0]}}]"
    return [f"plan.{h}_hand.reference.levels={level}" for h in ("left", "right")]


@pytest.mark.parametrize("sign", ["", "-"], ids=["+y", "-y"])
def test_a_sideways_push_leans_the_com_by_minus_gamma_y(scenario_run, sign):
    """The same 30 N per hand along +y or -y: the CoM leans sideways by -gamma_y (mean over the force phase, the
    stepping's own sway averaged out), within 5 %."""
    _, m = scenario_run("test_case_1", *sideways(sign))
    assert not m["fell"]
    assert abs(m["expected_com_offset_y"]) > 0.05
    assert m["com_offset_y"] == pytest.approx(m["expected_com_offset_y"], rel=0.05)
    assert abs(m["com_offset_x"]) <= 0.005
