"""PreviewControlPG LeafSystem: consistency of its plan with the dynamics (4) it plans for, and the kappa = 1 ablation.

No open-loop LIPM is integrated here (it is unstable): each tick is checked against (4) with the true kappa, gamma.
"""

import numpy as np
import pytest

from lomanip.config import load_scenario
from lomanip.diagram import simulate_planner
from lomanip.dynamics import omega
from lomanip.preview import preview_gains
from lomanip.systems.block import as_block
from lomanip.systems.pattern_generator import PreviewControlPG, planned_scale_offset

HAND = """
  {side}_hand:
    contact: true
    position: [0.30, {y}, 0.85]
    reference:
      levels:
{levels}
"""


def scenario(levels: str, pg: str = "{}"):
    hands = "".join(HAND.format(side=s, y=y, levels=levels) for s, y in (("left", 0.25), ("right", -0.25)))
    return load_scenario(
        data=f"""
duration: 10.0
pg: {pg}
plan:
  footsteps: {{kind: in_place, num_steps: 11, start_time: 1.0, step_duration: 0.8}}
{hands}"""
    )


# 60 N total fore-aft (30 N per hand pushing the robot backward)
FORE_AFT = "        - {time: 0.5, ramp: 1.0, force: [-30, 0, 0]}"
# +-240 N total vertical: upward, then downward
VERTICAL = """        - {time: 0.5, ramp: 1.0, force: [0, 0, 120]}
        - {time: 5.0, ramp: 1.0, force: [0, 0, -120]}"""

W = omega(0.825)
SOLE = dict(half_length=0.10, half_width=0.04)


def true_residual_and_required_zmp(log):
    """|ddc^d - omega^2 (c^d - kappa z^d + gamma)| with the true (reference) kappa, gamma, and the ZMP the true
    dynamics need to realise the PG's CoM."""
    c, ddc, z = log["pg.com"][:, :2], log["pg.com_acc"][:, :2], log["pg.zmp"]
    kappa, gamma = log["ref.kappa"][:, 0], log["ref.gamma"]
    residual = np.abs(ddc - W**2 * (c - kappa[:, None] * z + gamma)).max(axis=1)
    required = (c - ddc / W**2 + gamma) / kappa[:, None]
    return residual, required


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name, levels in (("fore_aft", FORE_AFT), ("vertical", VERTICAL)):
        cfg = scenario(levels)
        out[name] = (cfg, simulate_planner(cfg))
    cfg = scenario(VERTICAL, "{kappa: one}")
    out["vertical_kappa_one"] = (cfg, simulate_planner(cfg))
    return out


@pytest.mark.parametrize("name", ["fore_aft", "vertical"])
def test_plan_satisfies_lipm_with_true_scale_and_offset(runs, name):
    cfg, log = runs[name]
    from lomanip.plan import ReferencePlan
    from lomanip.resolve import resolve

    residual, required = true_residual_and_required_zmp(log)
    assert residual.max() < 1e-6
    np.testing.assert_allclose(required, log["pg.zmp"], atol=1e-9)  # z^d is the foot ZMP that realises c^d
    # z^d stays inside the support polygon (convex hull of the CoP regions of the feet in contact)
    plan = ReferencePlan.from_config(resolve(cfg))
    k = np.arange(log.time.size)
    inside = plan.in_support(k, log["pg.zmp"], **SOLE)
    assert inside.all(), f"z^d leaves the support polygon at t = {log.time[~inside][:5]}"
    # and it tracks the reference ZMP once the initial transient is over
    assert np.abs(log["pg.zmp"] - log["ref.zmp_ref"])[log.time > 0.5].max() < 0.01


def test_external_forces_move_the_com_by_minus_gamma(runs):
    _, log = runs["fore_aft"]
    # the force held constant, the steps in place moving nothing along x (the last one ends at 9.8 s): along x the CoM
    # rests where c = kappa z - gamma = -gamma (z = 0); 60 N backward at 0.85 m: CoM forward. The preview law's
    # equilibrium is exact (its gains sum to the state gain), so only the solver's rounding is left
    gamma = log["ref.gamma"]
    k = np.searchsorted(log.time, 9.9)
    c = log["pg.com"][k, 0]
    assert gamma[k, 0] == pytest.approx(-60 * 0.85 / (62.4 * 9.80665), rel=1e-9)
    assert c == pytest.approx(-gamma[k, 0], abs=1e-6)


def test_kappa_forced_to_one_misplaces_the_zmp_under_vertical_forces(runs):
    """The paper's Fig. 9(C) effect without a simulator: the true dynamics need a ZMP >= 1 cm off the reference."""
    cfg, log = runs["vertical_kappa_one"]
    _, required = true_residual_and_required_zmp(log)
    dev = np.linalg.norm(required - log["ref.zmp_ref"], axis=1)
    contact = log["ref.contact_phase"]
    single = (contact.sum(axis=1) == 1) & (log.time > 2.0)
    under_force = single & ((log.time < 5.0) | (log.time > 6.0))
    # every single-support phase under a steady vertical force shows the error
    phase_id = np.cumsum(np.diff(np.r_[0, under_force.astype(int)]) == 1)
    for pid in np.unique(phase_id[under_force]):
        assert dev[under_force & (phase_id == pid)].max() >= 0.01
    # the full method, same scenario: the required ZMP is the reference (to the PG's tracking error)
    _, log_full = runs["vertical"]
    _, req_full = true_residual_and_required_zmp(log_full)
    dev_full = np.linalg.norm(req_full - log_full["ref.zmp_ref"], axis=1)
    assert dev_full[single].max() < 0.005
    assert np.median(dev[under_force]) > 5 * np.median(dev_full[under_force])


def test_pg_ablation_switches():
    kappa = np.array([0.6, 1.4])
    gamma = np.array([[0.1, 0.0], [-0.1, 0.02]])
    k, g = planned_scale_offset(kappa, gamma, "one", "use")
    np.testing.assert_array_equal(k, [1, 1])
    np.testing.assert_array_equal(g, gamma)
    k, g = planned_scale_offset(kappa, gamma, "model", "ignore")
    np.testing.assert_array_equal(k, [1, 1])
    np.testing.assert_array_equal(g, np.zeros((2, 2)))
    with pytest.raises(ValueError, match="kappa_mode"):
        PreviewControlPG(preview_gains(0.01, W, 1.0), 0.825, [0, 0], kappa_mode="zero")


def test_pg_system_single_tick_matches_preview_law():
    """One discrete update of the LeafSystem is the preview law (12) on kappa z_ref - gamma."""
    gains = preview_gains(0.01, W, 1.0)
    n_h = gains.horizon_steps
    pg = as_block("pg", PreviewControlPG(gains, 0.825, [0.01, -0.02]))
    ctx = pg.CreateDefaultContext()
    rng = np.random.default_rng(0)
    z = rng.uniform(-0.1, 0.1, (n_h + 1, 2))
    kappa = rng.uniform(0.7, 1.3, n_h + 1)
    gamma = rng.uniform(-0.05, 0.05, (n_h + 1, 2))
    pg.GetInputPort("zmp_ref_horizon").FixValue(ctx, z.ravel())
    pg.GetInputPort("kappa_horizon").FixValue(ctx, kappa)
    pg.GetInputPort("gamma_horizon").FixValue(ctx, gamma.ravel())
    x0 = np.array([[0.01, -0.02], [0, 0], [0, 0]])
    ref = kappa[1:, None] * z[1:] - gamma[1:]
    expected = gains.A @ x0 + np.outer(gains.B[:, 0], gains.K_ff @ ref - gains.K_fb @ x0)
    upd = pg.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().get_value()
    np.testing.assert_allclose(upd.reshape(2, 3).T, expected, rtol=1e-12)
    # outputs of the initial state
    np.testing.assert_allclose(pg.GetOutputPort("com").Eval(ctx), [0.01, -0.02, 0.825])
    np.testing.assert_allclose(pg.GetOutputPort("zmp").Eval(ctx), (np.array([0.01, -0.02]) + gamma[0]) / kappa[0])
    np.testing.assert_allclose(pg.GetOutputPort("dcm").Eval(ctx), [0.01, -0.02])
