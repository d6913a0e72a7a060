"""Terrain in the plant only: steps and slopes where the floor says, and a foot standing on a +2 cm step measured
where the plant puts its contact (the F/T centre of pressure against the contact results', as on the flat floor)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from lomanip.config import TerrainConfig, load_scenario
from lomanip.diagram import build_closed_loop
from lomanip.objects.floor import terrain_height

STEP_UP = """description: the left foot steps 0.3 m forward onto a 2 cm step; the right stays on the flat floor
duration: 3.5
plan:
  footsteps:
    kind: list
    start_time: 0.5
    step_duration: 1.2
    double_support_ratio: 0.3
    swing_height: 0.06
    limits: {max_forward: 0.35}
    steps: [{foot: left, x: 0.3, y: 0.105}]
floor:
  terrain: [{name: step, center: [0.45, 0.16], size: [0.6, 0.25], height: 0.02}]
"""


def test_the_terrain_is_where_its_pieces_say():
    step = TerrainConfig(name="s", center=[1.0, 0.0], size=[0.4, 0.4], height=0.02)
    ramp = TerrainConfig(name="r", center=[3.0, 0.0], size=[1.0, 2.0], height=0.02, slope_deg=2.0, direction_deg=90.0)
    assert terrain_height([step], (1.1, 0.1)) == pytest.approx(0.02)
    assert terrain_height([step], (1.3, 0.0)) == 0.0
    assert terrain_height([ramp], (3.0, 0.3)) == pytest.approx(0.02 + 0.3 * np.tan(np.radians(2.0)), abs=1e-9)
    assert terrain_height([ramp], (3.0, -0.3)) == pytest.approx(0.02 - 0.3 * np.tan(np.radians(2.0)), abs=1e-9)


def contact_cop(plant, context, body) -> tuple[np.ndarray, float]:
    """The centre of pressure (xy) and the normal force of the point contacts on ``body``."""
    results = plant.get_contact_results_output_port().Eval(context)
    moment, fz = np.zeros(2), 0.0
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        f = info.contact_force()  # on body B
        if info.bodyB_index() == body.index():
            sign = 1.0
        elif info.bodyA_index() == body.index():
            sign = -1.0
        else:
            continue
        moment += sign * f[2] * info.contact_point()[:2]
        fz += sign * f[2]
    return moment / fz, fz


def test_a_foot_on_a_2cm_step_reads_its_contact_where_the_plant_puts_it():
    cfg = load_scenario(data=STEP_UP)
    loop = build_closed_loop(cfg)
    sim = Simulator(loop.diagram)
    sim.Initialize()
    root = sim.get_mutable_context()
    plant, est = loop.plant, loop.systems["est"]
    sim.AdvanceTo(3.4)  # the left foot on the step, both loaded
    pc, ec = plant.GetMyContextFromRoot(root), est.GetMyContextFromRoot(root)
    left_sole = est.GetOutputPort("left_sole_pose").Eval(ec)
    assert left_sole[2] == pytest.approx(0.02, abs=0.005)  # it stands on the step
    for side in ("left", "right"):
        cop, fz = contact_cop(plant, pc, loop.robot.foot_bodies[side])
        assert fz > 100.0, side
        np.testing.assert_allclose(est.GetOutputPort(f"{side}_cop").Eval(ec), cop, atol=0.002, err_msg=side)


@pytest.mark.slow
def test_pushes_the_cart_over_an_uneven_floor_it_does_not_know(scenario_run):
    """cart_pushing with a 1.5 cm step under the left foot's path and a 2.5 deg bump under the robot and the cart,
    the controller planning on flat ground (the paper's Fig. 13B): it stands and brings the cart to its plan."""
    _, m = scenario_run("cart_pushing_uneven")
    assert not m["fell"], m["fall_reason"]
    assert m["max_base_tilt_deg"] <= 5.0
    assert m["object_final_error_m"] <= 0.05
