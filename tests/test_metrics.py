"""Metrics computed from a log alone: force_error_response on a synthetic log with known window means."""

import numpy as np
import pytest

from lomanip.logs import Log
from lomanip.metrics import force_error_response


def synthetic_log():
    t = np.arange(0.0, 2.0, 0.002)
    inside = (t >= 0.5) & (t < 1.5)

    def channel(value_inside, value_outside=9.0):
        x = np.where(inside, value_inside, value_outside)
        return np.stack([x, np.zeros_like(x)], axis=1)

    ch = {
        "st.gamma_error": channel(-0.010),
        "st.gamma_error_low": channel(-0.008),
        "st.dcm_error": channel(-0.013),
        "st.zmp_command": channel(0.100 - 0.015),
        "pg.zmp": channel(0.100, 0.0),
        "est.zmp": channel(0.100 - 0.021),
        "est.dcm": channel(0.200 - 0.012),
        "pg.dcm": channel(0.200, 0.0),
    }
    return Log(time=t, channels=ch)


def test_force_error_response_means_over_the_window_only():
    r = force_error_response(synthetic_log(), 0.5, 1.5)
    assert r["gamma_bar"] == pytest.approx(-0.010)
    assert r["gamma_bar_low"] == pytest.approx(-0.008)
    assert r["dcm_error_st"] == pytest.approx(-0.013)
    assert r["dcm_error_pg"] == pytest.approx(-0.012)
    assert r["zmp_command_error"] == pytest.approx(-0.015)
    assert r["zmp_error"] == pytest.approx(-0.021)
    assert r["zmp_overshoot"] == pytest.approx(1.4)
    assert r["dcm_per_gamma"] == pytest.approx(1.3)


def test_force_error_response_of_an_empty_window_is_empty():
    assert force_error_response(synthetic_log(), 5.0, 6.0) == {}
