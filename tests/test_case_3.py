"""Test case 3 (the paper's Fig. 10): an unplanned sinusoidal hand force, periods 2, 5 and 10 s."""

import pytest


pytestmark = pytest.mark.slow
PERIODS = ("2s", "5s", "10s")


@pytest.fixture(scope="module")
def runs(scenario_run):
    return {"on": scenario_run("test_case_3"), "off": scenario_run("test_case_3", "st.force_error_compensation=false")}


def window(runs, which, name):
    return runs[which][1]["disturbance_windows"][name]


def test_full_method_does_not_fall(runs):
    assert not runs["on"][1]["fell"]


def test_gamma_split_slow_to_com_strategy_fast_to_zmp_strategy(runs):
    assert window(runs, "on", "10s")["gamma_L_share"] >= 0.7
    assert window(runs, "on", "2s")["gamma_H_share"] >= 0.7


def completed_windows(runs) -> list[str]:
    """The disturbance windows the uncompensated run finished before its fall (all of them if it did not fall);
    nominal ends from the full run."""
    off = runs["off"][1]
    if not off["fell"]:
        return list(PERIODS)
    done = [p for p in PERIODS if window(runs, "on", p)["end"] < off["fall_time"]]
    assert done, "the uncompensated run fell before completing a window"
    return done


def test_compensation_reduces_zmp_error(runs):
    """Without compensation the ZMP error is >= 2x the full method's in the 10 s window and larger in the 2 s and 5 s
    ones, or the run falls; when it falls, the windows it completed must show a larger ZMP error."""
    if runs["off"][1]["fell"]:
        for p in completed_windows(runs):
            assert window(runs, "off", p)["zmp_err_rms"] > window(runs, "on", p)["zmp_err_rms"], p
        return
    assert window(runs, "off", "10s")["zmp_err_rms"] >= 2.0 * window(runs, "on", "10s")["zmp_err_rms"]
    for p in ("2s", "5s"):
        assert window(runs, "off", p)["zmp_err_rms"] > window(runs, "on", p)["zmp_err_rms"]


def test_compensation_reduces_com_error(runs):
    """Without compensation com_err_rms is >= 2.5x the full method's at every period, or the uncompensated run
    falls (its steady ZMP offset is several times the disturbance with the paper's gains). When it falls, the CoM
    error of every window it completed must already exceed the full method's."""
    if runs["off"][1]["fell"]:
        for p in completed_windows(runs):
            assert window(runs, "off", p)["com_err_rms"] > window(runs, "on", p)["com_err_rms"], p
        return
    for p in PERIODS:
        assert window(runs, "off", p)["com_err_rms"] >= 2.5 * window(runs, "on", p)["com_err_rms"]
