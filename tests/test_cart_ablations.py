"""Cart pushing ablations: the ST's force-error compensation off, the PG told nothing of the hand wrenches, and both.

The criterion is the DCM's distance from balance (``dcm_error_balance_rms``: the target (19a) given the force error
each run measures), together with the fall in the sticky region (tests/test_cart_sticky_region.py). The DCM error
against the PG's xi^d is not: the CoM strategy moves the DCM off xi^d on purpose, and the last test here measures why
the uncompensated robot stays near xi^d."""

import pytest

from lomanip.config import StConfig
from lomanip.metrics import force_error_response

pytestmark = pytest.mark.slow
VARIANTS = {
    "full": (),
    "no_compensation": ("st.force_error_compensation=false",),
    "pg_ignores_hands": ("pg.hand_wrenches=ignore",),
    "both_off": ("pg.hand_wrenches=ignore", "st.force_error_compensation=false"),
}


@pytest.fixture(scope="module")
def results(scenario_run):
    return {name: scenario_run("cart_pushing", *sets) for name, sets in VARIANTS.items()}


@pytest.fixture(scope="module")
def runs(results):
    return {name: r[1] for name, r in results.items()}


def test_the_full_method_and_every_ablation_push_the_cart(runs):
    """At cart_pushing's 15 N force errors none of them falls (see tests/test_cart_sticky_region.py for errors that
    do topple the uncompensated robot), and each brings the cart to its plan."""
    for name, m in runs.items():
        assert not m["fell"], (name, m["fall_time"], m["fall_reason"])
        assert m["object_final_error_m"] <= 0.05, name


def test_compensation_shrinks_the_stabilizers_own_dcm_error(runs):
    """Against the ST's target (19b), the compensation helps, and helps more when the PG ignored the hands."""
    full, off, both = runs["full"], runs["no_compensation"], runs["both_off"]
    assert off["fell"] or off["dcm_error_st_rms"] > full["dcm_error_st_rms"]
    assert both["fell"] or both["dcm_error_st_rms"] > 1.3 * runs["pg_ignores_hands"]["dcm_error_st_rms"]
    assert both["fell"] or both["zmp_error_rms"] > 1.5 * full["zmp_error_rms"]
    assert both["fell"] or both["max_base_tilt_deg"] > 2.0 * full["max_base_tilt_deg"]


def test_compensation_keeps_the_dcm_near_the_one_that_balances_the_measured_hand_wrenches(runs):
    """Against one definition for every run — (19a) with each run's *measured* gamma_bar_L, the target the full ST
    would track given the hand wrenches that run feels — the uncompensated robot stays at least twice as far from
    balance, three times with the PG blind as well. The PG-relative metric cannot show this: it counts the CoM
    strategy's shift as error."""
    full, off, both = runs["full"], runs["no_compensation"], runs["both_off"]
    assert off["fell"] or off["dcm_error_balance_rms"] >= 2.0 * full["dcm_error_balance_rms"]
    assert both["fell"] or both["dcm_error_balance_rms"] >= 3.0 * full["dcm_error_balance_rms"]
    # the full method's ST tracks exactly this reference (19a): its two metrics coincide
    assert full["dcm_error_balance_rms"] == pytest.approx(full["dcm_error_st_rms"], rel=1e-9)


# 4.5-10 s: the cart's front pads are on region b (0.25), its rear ones on a (0.10): a sustained ~10 N force error
STRADDLE = (4.5, 10.0)


def test_the_uncompensated_robot_balances_part_of_the_force_error_itself(results):
    """Why the DCM error against the PG's xi^d does not grow without compensation. The ST's model of the robot (15)
    has the foot ZMP follow its command; without compensation the loop (14), (26) then settles at
    xi_bar = gamma_bar / (k_p - 1), 4 gamma_bar at the paper's k_p = 1.25 (tests/test_stabilizer.py checks this on
    LipmZmpLagPlant). The position-controlled humanoid instead puts its measured ZMP further than the command (its
    stiffness balances part of the force error before the per-stance ankle damping brings the CoP back), so its DCM
    error stays near gamma_bar. The full method's DCM stands off the PG's by the CoM strategy's gamma_bar_L (19a), as
    designed. Had the robot followed (15), the uncompensated DCM error would be at least twice the full method's."""
    full = force_error_response(results["full"][0], *STRADDLE)
    off = force_error_response(results["no_compensation"][0], *STRADDLE)
    assert full["gamma_bar"] < -0.005 and off["gamma_bar"] < -0.005  # pushed back: more resistance than planned
    model = 1.0 / (StConfig().k_p - 1.0)  # kappa k_tilde_p = k_p by (25)
    assert off["zmp_overshoot"] >= 1.2, off  # the measured ZMP goes further than its command
    assert off["dcm_per_gamma"] <= 0.5 * model, off  # far below (15)'s 4
    assert off["dcm_per_gamma"] >= 1.0, off  # the DCM error grows with the force error, the way (14) says
    # the full method: its ST target absorbs the error (xi_bar' ~ 0) and its DCM is off the PG's by -gamma_bar_L
    assert abs(full["dcm_error_st"]) <= 0.15 * abs(full["gamma_bar"]), full
    assert full["dcm_error_pg"] == pytest.approx(-full["gamma_bar_low"], rel=0.15), full
    assert model * abs(off["gamma_bar"]) >= 2.0 * abs(full["dcm_error_pg"])
