"""The robot model's ZMP lag rho of (15) at a period is the one scripts/identify_zmp_lag.py identifies there."""

import sys
from pathlib import Path

import pytest

from lomanip.robot import load_robot_model

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from identify_zmp_lag import identify  # noqa: E402

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("dt", [0.002, 0.005])
def test_the_model_rho_is_the_identified_one(dt):
    r = identify(sets=[f"controller.period={dt}"])
    assert r["steps"] == 8
    assert r["rho"] == pytest.approx(load_robot_model("jvrc1").zmp_lag_rho(dt), rel=0.05)
