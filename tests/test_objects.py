"""The object layer: a kind defined here alone runs in the closed loop; hands in a frame that walks with the plan;
the walking frame; the carried box's planned wrenches; no object kind is named by the builder, the blocks or the
metrics."""

from pathlib import Path

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import FixedOffsetFrame, LinearBushingRollPitchYaw, RotationalInertia, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from lomanip.config import ConfigError, GraspConfig, load_scenario, resolve_scenario_path
from lomanip.diagram import hand_defaults, scenario_setup
from lomanip.dynamics import GRAVITY, zmp_scale_offset_arrays
from lomanip.objects import KINDS, ManipulatedObject, ObjectParams, PlantHandles, make_object, register
from lomanip.objects.base import GRASP_STABILITY_LIMIT, grasp_stability
from lomanip.objects.planning import compose_poses, planar_to_pose, walking_frame
from lomanip.overrides import apply_overrides
from lomanip.runner import run_scenario
from lomanip.spatial import rotation_rpy

ROOT = Path(__file__).resolve().parents[1]


class Dumbbell(ManipulatedObject):
    """A 3 kg point mass in the right hand, 0.35 m ahead of the walking frame at 0.9 m: a kind of the test's own."""

    kind = "test_dumbbell"
    held_hands = ("right",)

    def model_params(self):
        return ObjectParams(3.0, np.zeros(3), np.array([0.1, 0.1, 0.1]), None, None)

    def planned_pose(self, times, walking):
        return compose_poses(planar_to_pose(walking), [0.35, -0.2, 0.9])

    def grasp_points(self):
        return {"right": np.zeros(3)}

    def planned_hand_wrenches(self, times, pose):
        f = np.zeros((times.size, 3))
        f[:, 2] = -self.expected.mass * GRAVITY
        return {"right": (f, np.zeros_like(f))}

    def add_to_plant(self, plant):
        instance = plant.AddModelInstance(self.kind)
        return PlantHandles(instance, plant.AddRigidBody(self.kind, instance, self.spatial_inertia(self.actual)))


@pytest.fixture
def dumbbell():
    register(Dumbbell)
    yield Dumbbell
    KINDS.pop(Dumbbell.kind)


def test_a_kind_defined_in_a_test_runs_in_the_closed_loop(dumbbell):
    cfg = load_scenario(data="description: d\nduration: 1.5\nobject: {kind: test_dumbbell, "
                             "grasp: {force_stiffness: 10000.0, force_damping: 300.0}}\n")
    log, m = run_scenario(cfg)
    assert not m["fell"]
    assert m["object_grasp_error_max_m"] <= 0.02  # held where it was planned, relative to the hand
    right = log["est.hand_wrenches"].reshape(-1, 2, 9)[:, 1, 8]
    assert np.mean(right[log.time > 0.5]) == pytest.approx(-3.0 * GRAVITY, rel=0.05)  # the hand carries it
    assert np.allclose(log["ref.left_hand_wrench"], 0.0)  # the left hand has no task
    assert log["ref.kappa"][0, 0] == pytest.approx(1.0 + 3.0 / 62.4, rel=0.01)


def test_an_unknown_kind_is_named():
    with pytest.raises(ConfigError, match=r"object\.kind: must be one of \['none', 'bobbin', 'box', 'cart'\], got 'crate'"):
        make_object(load_scenario(data="object: {kind: crate}"))


def test_the_builder_blocks_and_metrics_name_no_object_kind():
    sources = [*sorted((ROOT / "lomanip" / "diagram").glob("*.py")), *sorted((ROOT / "lomanip" / "systems").glob("*.py")),
               ROOT / "lomanip" / "metrics.py", ROOT / "lomanip" / "plan.py", ROOT / "lomanip" / "runner.py",
               ROOT / "lomanip" / "plots.py"]
    for path in sources:
        text = path.read_text().lower()
        for kind in KINDS:
            assert kind not in text.replace("object.kind", ""), (path.name, kind)


def walking_scenario(extra: str = "") -> str:
    return ("description: w\nduration: 8.0\nplan:\n  footsteps: {kind: walk, start_time: 1.0, step_duration: 0.8, "
            "segments: [[0.6, 0.0, 0.0], [0.0, 0.0, 45.0]]}\n" + extra)


def test_the_walking_frame_moves_smoothly_from_the_start_to_the_final_midpoint():
    setup = scenario_setup(load_scenario(data=walking_scenario()))
    plan = setup.plan
    frame = walking_frame(plan.feet, plan.times, 0.8)
    np.testing.assert_allclose(frame[0], [0.0, 0.0, 0.0], atol=1e-12)
    final = plan.footsteps.feet_before_step()[-1]
    np.testing.assert_allclose(frame[-1, :2], 0.5 * (final["left"][:2] + final["right"][:2]), atol=1e-9)
    assert frame[-1, 2] == pytest.approx(np.radians(45.0), abs=1e-9)
    speed = np.linalg.norm(np.diff(frame[:, :2], axis=0), axis=1) / plan.dt
    assert speed.max() <= 1.2 * 0.15 / 0.8  # at most about the walking speed (0.15 m steps of 0.8 s)


def test_a_hand_task_in_the_walking_frame_walks_with_the_robot_and_its_wrench_enters_the_ext_zmp():
    hand = "  left_hand: {contact: true, frame: midpoint, position: [0.3, 0.25, 1.0], reference: {levels: [{time: 0.0, " \
           "ramp: 0.5, force: [0.0, 0.0, -40.0]}]}}\n"
    cfg = load_scenario(data=walking_scenario(hand))
    plan = scenario_setup(cfg).plan
    frame = planar_to_pose(walking_frame(plan.feet, plan.times, 0.8))
    expected = compose_poses(frame, [0.3, 0.25, 1.0])
    np.testing.assert_allclose(plan.hands["left"]["pose"][:, :3], expected[:, :3], atol=1e-9)
    end = plan.hands["left"]["pose"][-1]
    assert end[0] == pytest.approx(0.6 + 0.05 * np.sqrt(0.5), abs=1e-6)  # it walked ...

    start = plan.hands["left"]["pose"][0]  # ... and turned with the frame, keeping its orientation in it
    np.testing.assert_allclose(rotation_rpy(end[3:]), rotation_rpy([0, 0, np.radians(45.0)]) @ rotation_rpy(start[3:]),
                               atol=1e-9)
    # (3d)-(3f) at the moving hand position: gamma follows the hand
    k = plan.times.size // 2
    p = plan.hands["left"]["pose"][k:k + 1, None, :3]
    f = plan.hands["left"]["force"][k:k + 1, None, :]
    kappa, gamma = zmp_scale_offset_arrays(plan.mass, p, f, np.zeros_like(f), 0.0)
    np.testing.assert_allclose(plan.gamma[k], gamma[0], atol=1e-12)
    assert plan.kappa[k] == pytest.approx(kappa[0], abs=1e-12)


def test_an_unset_hand_position_in_the_walking_frame_is_the_nominal_grippers():
    cfg = load_scenario(data=walking_scenario("  right_hand: {contact: true, frame: midpoint}\n"))
    setup = scenario_setup(cfg)

    start = hand_defaults(setup.ctrl, cfg.plan.midpoint)["right"]
    np.testing.assert_allclose(setup.plan.hands["right"]["pose"][0], start, atol=1e-9)


def test_the_carried_boxs_planned_wrench_is_its_weight_and_inertial_force_split_over_the_hands():
    cfg = apply_overrides(load_scenario(resolve_scenario_path("carry_box")), ["object.expected.mass=6.0"])
    box = make_object(cfg)
    assert box.actual.mass == 5.0 and box.expected.mass == 6.0  # the plan uses the expected mass
    dt = 0.002
    t = np.arange(0.0, 2.0, dt)
    planar = np.zeros((t.size, 3))
    planar[:, 0] = 0.5 * 0.4 * t**2  # accelerating at 0.4 m/s^2
    pose = box.planned_pose(t, planar)
    f, moment = box.planned_hand_wrenches(t, pose)["left"]
    mid = t.size // 2
    np.testing.assert_allclose(f[mid], [-0.5 * 6.0 * 0.4, 0.0, -0.5 * 6.0 * GRAVITY], rtol=1e-6)
    assert not moment.any()


# ------------------------------------------------------------------------------------------- what a kind is given
class DeclaredDumbbell(Dumbbell):
    """The dumbbell, declaring the parameters it uses: its actual mass (``spatial_inertia``) and expected mass."""

    kind = "test_declared_dumbbell"
    actual_fields = ("mass",)
    expected_fields = ("mass",)


@pytest.fixture
def declared():
    register(DeclaredDumbbell)
    yield DeclaredDumbbell
    KINDS.pop(DeclaredDumbbell.kind)


def test_a_kind_takes_the_fields_it_declares_and_refuses_the_others(dumbbell, declared):
    obj = make_object(load_scenario(data="object: {kind: test_declared_dumbbell, actual: {mass: 4.0}}"))
    assert obj.actual.mass == 4.0 and obj.expected.mass == 4.0
    assert obj.spatial_inertia(obj.actual).get_mass() == 4.0  # the plant's body
    for section, value in (("actual", "{com: [0, 0, 0.1]}"), ("expected", "{friction: 0.2}"),
                           ("actual", "{size: [1, 1, 1]}")):
        field = value[1:].split(":")[0]
        with pytest.raises(ConfigError, match=rf"object\.{section}\.{field}: a test_declared_dumbbell does not use it"):
            make_object(load_scenario(data=f"object: {{kind: test_declared_dumbbell, {section}: {value}}}"))
    # a kind that declares nothing takes nothing, and no kind takes a motion field it does not move by
    with pytest.raises(ConfigError, match=r"object\.actual\.mass: a test_dumbbell does not use it .*takes \[\]"):
        make_object(load_scenario(data="object: {kind: test_dumbbell, actual: {mass: 4.0}}"))
    with pytest.raises(ConfigError, match=r"object\.follow_distance: a test_dumbbell does not use it"):
        make_object(load_scenario(data="object: {kind: test_dumbbell, follow_distance: 1.0}"))


def test_no_object_takes_no_object_field():
    assert make_object(load_scenario(data="object: {kind: none}")) is None
    with pytest.raises(ConfigError, match=r"object\.grasp\.force_stiffness: there is no object to use it"):
        make_object(load_scenario(data="object: {grasp: {force_stiffness: 10.0}}"))


@pytest.mark.parametrize("inertia,ok", [
    ([1.0, 1.0, 2.0, 0.0, 0.0, 0.0], True),  # a flat plate: Izz = Ixx + Iyy exactly
    ([1.0, 1.0, 2.001, 0.0, 0.0, 0.0], False),
    ([1.0, 1.0, 10.0, 0.0, 0.0, 0.0], False),
    ([-1.0, 1.0, 1.0, 0.0, 0.0, 0.0], False),
    ([1.0, 1.0, 1.0, 0.9, 0.9, 0.9], False),  # the diagonal passes; its principal moments [0.1, 0.1, 2.8] do not
    ([1.0, 1.0, 1.0, 1.0, 0.0, 0.0], False),  # singular: a principal moment 0
])
def test_an_inertia_is_a_bodys_or_refused(inertia, ok):
    """Positive definite and the triangle inequality on the principal moments, in any frame: exactly what Drake's
    SpatialInertia accepts."""
    R = rotation_rpy([0.3, -0.5, 1.1])
    I = R @ np.array([[inertia[0], inertia[3], inertia[4]], [inertia[3], inertia[1], inertia[5]],
                      [inertia[4], inertia[5], inertia[2]]]) @ R.T
    for values in (inertia, [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]):  # the same body, turned
        text = "object: {kind: box, actual: {inertia: [%s]}}" % ", ".join(f"{v:.12g}" for v in values)
        if ok:
            load_scenario(data=text)
            assert RotationalInertia(*values).CouldBePhysicallyValid()
        else:
            with pytest.raises(ConfigError, match=r"object\.actual\.inertia: must (be positive definite|satisfy the "
                                                  r"triangle inequality)"):
                load_scenario(data=text)


def _held_by_two_bushings(mass, inertia, grasp, h, duration=1.0):
    """A free body held at (0, +-0.2, 0) by two LinearBushingRollPitchYaw to the world (``grasp``'s gains), under
    gravity, started turning at 0.1 rad/s: its largest speed over ``duration`` (inf: it diverged)."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=h, discrete_contact_approximation="sap"), builder)
    body = plant.AddRigidBody("b", SpatialInertia.MakeFromCentralInertia(mass, np.zeros(3),
                                                                         RotationalInertia(*inertia)))
    for y in (0.2, -0.2):
        at = plant.AddFrame(FixedOffsetFrame(f"grasp{y}", body.body_frame(), RigidTransform([0.0, y, 0.0])))
        hand = plant.AddFrame(FixedOffsetFrame(f"hand{y}", plant.world_frame(), RigidTransform([0.0, y, 1.0])))
        plant.AddForceElement(LinearBushingRollPitchYaw(
            hand, at, [grasp.torque_stiffness] * 3, [grasp.torque_damping] * 3, [grasp.force_stiffness] * 3,
            [grasp.force_damping] * 3))
    plant.Finalize()
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    pctx = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetFreeBodyPose(pctx, body, RigidTransform([0.0, 0.0, 1.0]))
    plant.SetVelocities(pctx, np.array([0.1, 0.1, 0.1, 0.0, 0.0, 0.0]))
    sim = Simulator(diagram, ctx)
    top = 0.0
    for t in np.arange(0.05, duration + 1e-9, 0.05):
        try:
            sim.AdvanceTo(t)
        except RuntimeError:  # turned to a bushing's gimbal lock: it has diverged
            return np.inf
        v = plant.GetVelocities(pctx)
        top = max(top, float(np.max(np.abs(v)))) if np.all(np.isfinite(v)) else np.inf
    return top


def test_the_grasp_stability_bound_is_where_the_plant_diverges():
    """The carried box's grasp on a 5 kg body whose inertia shrinks: ``grasp_stability`` above 4 diverges in the plant
    (explicit force elements), below it holds; the check refuses from 2 (a factor 2 margin)."""
    grasp = GraspConfig(force_stiffness=10000.0, force_damping=300.0, torque_stiffness=200.0, torque_damping=4.0)
    points = [[0.0, 0.2, 0.0], [0.0, -0.2, 0.0]]
    results = {}
    for size in (0.13, 0.14, 0.3):  # the inertia of a 5 kg cube of that size
        i = 5.0 * 2 * size * size / 12
        value, rotation = grasp_stability(5.0, np.zeros(3), i * np.eye(3), points, grasp, 0.001)
        assert rotation
        results[size] = (value, _held_by_two_bushings(5.0, [i, i, i], grasp, 0.001))
    assert results[0.13][0] == pytest.approx(4.63, abs=0.01) and results[0.13][1] > 1e2  # diverged
    assert results[0.14][0] == pytest.approx(3.99, abs=0.01) and results[0.14][1] < 0.2  # held (0.1 rad/s at start)
    assert results[0.3][0] < GRASP_STABILITY_LIMIT and results[0.3][1] < 0.2
