"""The default ZMP lag rho of (15) is the one scripts/identify_zmp_lag.py identifies on the simulated robot."""

import sys
from pathlib import Path

import pytest

from lomanip.config import StConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from identify_zmp_lag import identify  # noqa: E402

pytestmark = pytest.mark.slow


def test_default_rho_is_the_identified_one():
    r = identify()
    assert r["steps"] == 8
    assert r["rho"] == pytest.approx(StConfig().zmp_lag_rho, rel=0.05)
