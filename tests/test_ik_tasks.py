"""The IK as a list of tasks: a kind defined here, registered and added through config, drives the robot as it says
while the built-in tasks hold, and leaves the solution as it was at weight 0; the shipped kinds (frame_height,
frame_position) reach their targets; bad ``ik.tasks`` entries are ConfigErrors naming the field."""

import dataclasses
import math

import numpy as np
import pytest

from lomanip.config import ConfigError, IkConfig, load_scenario
from lomanip.config.controller import IkTaskConfig
from lomanip.config.scenario import dump_scenario
from lomanip.config.schema import Section, num, undeclared_numeric_fields
from lomanip.ik import TASK_KINDS, IkTask, TickTargets, WholeBodyIK, build_tasks, integrate_configuration, register_task
from lomanip.layouts import FEET, HANDS
from lomanip.posture import control_robot

DT = 0.002
ELBOW = "L_ELBOW_P_S"  # the left elbow's pitch link (its inboard joint: L_ELBOW_P)


@dataclasses.dataclass
class JointAngleParams(Section):
    angle: float = num(0.0, -math.pi, math.pi, "rad")


@register_task
class InboardJointAngle(IkTask):
    """The test's own kind: the revolute joint that moves ``frame``'s body held at ``params.angle``. One row, constant:
    a 1 at the joint's velocity; desired velocity k (angle - q_joint)."""

    kind = "test_inboard_joint_angle"
    params_schema = JointAngleParams
    needs_frame = True
    size = 1

    def bind(self, ik, J, w):
        super().bind(ik, J, w)
        joint = ik.plant.get_joint(_inboard_joint(ik.plant, self.frame.body()))
        self.q_index, v_index = joint.position_start(), joint.velocity_start()
        J[0, v_index] = 1.0

    def update(self, q, t):
        e = self.params.angle - float(q[self.q_index])
        self.error = abs(e)
        return (self.k * e,)


def _inboard_joint(plant, body):
    """The index of the joint whose child is ``body``."""
    (index,) = [j for j in plant.GetJointIndices(body.model_instance()) if plant.get_joint(j).child_body() is body]
    return index


@pytest.fixture(scope="module")
def robot():
    return control_robot()


def standing(ik, q):
    """solve_floats' targets that hold ``q``'s CoM and soles where they are (yaw 0, no feed-forward), the hands
    inactive (their targets at the grippers)."""
    ik.set_q(q)
    foot = [list(ik.frame_pose(f"{s}_sole")[0]) + [0.0, 0.0, 0.0] for s in FEET]
    hand = [list(ik.frame_pose(f"{s}_gripper")[0]) + [0.0, -math.pi / 2, 0.0] for s in HANDS]
    return (ik.com().tolist(), [0.0] * 3, foot, [[0.0] * 6] * 2, hand, [False, False], 0.0)


def run(ik, q, args, ticks):
    for _ in range(ticks):
        q = integrate_configuration(q, ik.solve_floats(q, *args), DT)
    return q


def origin_of(robot, ik, q, name):
    """The world position of frame ``name``'s origin at ``q``."""
    ik.set_q(q)
    return robot.plant.GetFrameByName(name).CalcPoseInWorld(ik.ctx).translation()


def held(ik, q, args):
    """The built-in tasks' position errors at ``q`` (CoM, soles) after one more solve."""
    ik.solve_floats(q, *args)
    return ik.last_errors[:3]


def with_tasks(*entries, **fields) -> IkConfig:
    return IkConfig(tasks=[IkTaskConfig(**e) for e in entries], **fields).validate("ik")


def random_state(robot, rng):
    q = robot.q_nominal.copy()
    quat = np.array([1.0, 0.0, 0.0, 0.0]) + rng.normal(0.0, 0.1, 4)
    q[:4] = quat / np.linalg.norm(quat)
    q[7:] += rng.normal(0.0, 0.1, q.size - 7)
    return q


# ---------------------------------------------------------------------------------------------------- added kinds
def test_a_kind_defined_here_drives_its_joint_to_its_target_while_the_built_in_tasks_hold(robot):
    nominal = robot.q_nominal
    j = robot.plant.GetJointByName("L_ELBOW_P").position_start()
    target = nominal[j] + 0.4  # 23 deg less bent
    cfg = with_tasks({"kind": InboardJointAngle.kind, "frame": ELBOW, "weight": 1e4, "gain": 50.0,
                      "params": {"angle": target}})
    ik, plain = WholeBodyIK(robot, cfg, DT, nominal), WholeBodyIK(robot, IkConfig(), DT, nominal)
    assert [t.name for t in ik.tasks][-1] == InboardJointAngle.kind and ik._J.shape[0] == 34
    args = standing(ik, nominal)
    q = run(ik, nominal.copy(), args, 200)  # 0.4 s = 20 time constants
    # the joint reached its target, but for the posture's pull: w_post k_post 0.4 / (w k) = 4e-6 rad ...
    assert q[j] == pytest.approx(target, abs=1e-5)
    assert ik.task(InboardJointAngle.kind).error < 1e-5
    # ... while the CoM and the soles held (the arm's motion moved the CoM; the CoM task took it back)
    assert np.all(held(ik, q, args) < 1e-5)
    # and without the task the elbow stays where the posture holds it
    q_plain = run(plain, nominal.copy(), args, 200)
    assert abs(q_plain[j] - nominal[j]) < 1e-6


def test_an_added_task_of_weight_0_leaves_the_solution_as_the_built_in_ones(robot):
    """Weight 0: its rows add exact zeros to H and g; 200 random states and targets, hands active and not, near and
    far (joint limits binding: the bounded QP runs too)."""
    entries = [{"kind": InboardJointAngle.kind, "frame": ELBOW, "weight": 0.0, "params": {"angle": -1.0}},
               {"kind": "frame_height", "frame": "WAIST_R_S", "weight": 0.0, "params": {"height": 0.7}},
               {"kind": "frame_position", "frame": "R_ELBOW_P_S", "weight": 0.0, "params": {"x": 0.5}}]
    ik = WholeBodyIK(robot, with_tasks(*entries), DT, robot.q_nominal)
    plain = WholeBodyIK(robot, IkConfig(), DT, robot.q_nominal)
    rng = np.random.default_rng(11)
    worst = 0.0
    for k in range(200):
        q = random_state(robot, rng)
        com, com_vel, foot, foot_vel, hand, _, yaw = standing(plain, q)
        scale = 0.3 if k % 2 else 0.01
        com = (np.array(com) + rng.normal(0.0, scale, 3)).tolist()
        hand = (np.array(hand) + rng.normal(0.0, scale, (2, 6))).tolist()
        args = (com, com_vel, foot, foot_vel, hand, [bool(a) for a in rng.integers(0, 2, 2)], yaw)
        v, v_plain = ik.solve_floats(q, *args), plain.solve_floats(q, *args)
        worst = max(worst, np.abs(v - v_plain).max())
        np.testing.assert_array_equal(ik.last_errors, plain.last_errors)
    assert worst <= 1e-12
    assert plain.osqp_calls > 20 and ik.osqp_calls == plain.osqp_calls


def test_the_task_set_comes_from_config_built_in_tasks_first(robot):
    cfg = with_tasks({"kind": "frame_height", "frame": "WAIST_R_S"},
                     {"kind": "frame_height", "name": "elbow_height", "frame": ELBOW})
    names = [t.name for t in build_tasks(cfg, robot)]
    assert names == ["com", "left_sole", "right_sole", "left_gripper", "right_gripper", "base", "torso", "posture",
                     "frame_height", "elbow_height"]
    ik = WholeBodyIK(robot, cfg, DT, robot.q_nominal)
    assert [t.size for t in ik.tasks] == [3, 6, 6, 6, 6, 3, 3, 0, 1, 1]
    assert ik._J.shape == (35, robot.plant.num_velocities())
    # each task's rows are views of the one stacked Jacobian
    assert all(t.J.base is ik._J for t in ik.tasks)


def test_every_registered_kind_gives_its_params_ranges():
    assert {"frame_height", "frame_position"} <= set(TASK_KINDS)
    for cls in TASK_KINDS.values():
        assert cls.params_schema is None or undeclared_numeric_fields(cls.params_schema) == [], cls.kind

    @dataclasses.dataclass
    class Unranged(Section):
        gain: float = 1.0

    class Bad(InboardJointAngle):
        kind = "test_bad"
        params_schema = Unranged

    with pytest.raises(ValueError, match=r"Bad.params_schema: numbers without a range: \['Unranged.gain'\]"):
        register_task(Bad)
    assert "test_bad" not in TASK_KINDS


# ---------------------------------------------------------------------------------------------------- shipped kinds
def test_frame_height_raises_the_elbow_5cm_while_the_feet_and_com_hold(robot):
    nominal = robot.q_nominal
    z0 = origin_of(robot, WholeBodyIK(robot, IkConfig(), DT, nominal), nominal, ELBOW)[2]
    cfg = with_tasks({"kind": "frame_height", "frame": ELBOW, "weight": 1e4, "gain": 50.0,
                      "params": {"height": z0 + 0.05}})
    ik = WholeBodyIK(robot, cfg, DT, nominal)
    args = standing(ik, nominal)
    q = run(ik, nominal.copy(), args, 300)
    # within the posture's pull (2e-5 m); the CoM 1e-5 m off, the soles 3e-7 m
    assert origin_of(robot, ik, q, ELBOW)[2] == pytest.approx(z0 + 0.05, abs=5e-5)
    assert ik.task("frame_height").error < 5e-5
    assert np.all(held(ik, q, args) < 5e-5)


def test_frame_height_without_a_height_holds_the_nominal_one(robot):
    """Absent ``params.height``: the frame's height in the solver's q_nominal, read without moving the solver's
    context."""
    q_nominal = robot.q_nominal.copy()
    q_nominal[6] -= 0.05  # the base 5 cm lower than the robot's nominal posture
    z0 = origin_of(robot, WholeBodyIK(robot, IkConfig(), DT, q_nominal), q_nominal, "WAIST_R_S")[2]
    assert z0 == pytest.approx(0.8957, abs=1e-4)
    ik = WholeBodyIK(robot, with_tasks({"kind": "frame_height", "frame": "WAIST_R_S"}), DT, q_nominal)
    assert ik.task("frame_height").height == z0
    default = robot.plant.GetPositions(robot.plant.CreateDefaultContext())
    assert np.array_equal(robot.plant.GetPositions(ik.ctx), default)


def test_frame_position_holds_a_point_of_the_walking_frame(robot):
    nominal = robot.q_nominal
    cfg = with_tasks({"kind": "frame_position", "frame": ELBOW, "weight": 1e4, "gain": 50.0,
                      "params": {"y": 0.35}})
    ik = WholeBodyIK(robot, cfg, DT, nominal)
    task = ik.task("frame_position")
    p0 = origin_of(robot, ik, nominal, ELBOW)
    ik.set_q(nominal)
    mid = 0.5 * (ik.frame_pose("left_sole")[0] + ik.frame_pose("right_sole")[0])
    # x and z absent: the nominal posture's, in the walking frame (yaw 0 here); y given
    np.testing.assert_allclose(task.point, [p0[0] - mid[0], 0.35, p0[2] - mid[2]], atol=1e-12)
    args = standing(ik, nominal)
    q = run(ik, nominal.copy(), args, 300)
    # 6 cm out, within 1e-4 m (the posture's pull); the CoM 6e-5 m off
    np.testing.assert_allclose(origin_of(robot, ik, q, ELBOW), mid + task.point, atol=1.5e-4)
    assert np.all(held(ik, q, args) < 1e-4)
    # the walking frame: origin at the sole targets' mean, x along the target yaw
    t = TickTargets()
    t.foot = ([1.0, 0.1, 0.02, 0, 0, 0], [1.2, -0.1, 0.0, 0, 0, 0])
    t.yaw = math.pi / 2
    np.testing.assert_allclose(task.target(t), [1.1 - 0.35, 0.0 + task.point[0], 0.01 + task.point[2]], atol=1e-12)


def test_tasks_load_from_a_scenario_and_dump_with_it(robot):
    cfg = load_scenario(data="ik:\n  tasks:\n    - {kind: frame_height, frame: torso, weight: 100.0, gain: 20.0, "
                             "params: {height: 0.9}}\n")
    (entry,) = cfg.ik.tasks
    assert (entry.kind, entry.frame, entry.weight, entry.gain, entry.params) == ("frame_height", "torso", 100.0,
                                                                                  20.0, {"height": 0.9})
    task = WholeBodyIK(robot, cfg.ik, DT, robot.q_nominal).task("frame_height")
    assert task.height == 0.9 and task.frame is robot.torso_frame  # the robot's torso, whatever its link's name
    again = load_scenario(data=dump_scenario(cfg))
    assert again.ik.tasks == cfg.ik.tasks


# ---------------------------------------------------------------------------------------------------- bad entries
@pytest.mark.parametrize("entry,match", [
    ({"kind": "elbow"}, r"^ik\.tasks\[0\]\.kind: must be one of the IK task kinds \[.*'frame_height', "
                        r"'frame_position'.*\], got 'elbow'"),
    ({}, r"^ik\.tasks\[0\]\.kind: must be one of the IK task kinds"),
    ({"kind": "frame_height", "frame": "ELBOW"}, r"^ik\.tasks\[0\]\.frame: must name one of the robot's frames "
                                                 r"\['base', 'torso', 'left_sole', .*\] or a body or frame of "
                                                 r"its model \(\[.*'L_ELBOW_P_S'.*\]\), got 'ELBOW'$"),
    ({"kind": "frame_height"}, r"^ik\.tasks\[0\]\.frame: must name one of the robot's frames .*, got ''$"),
    ({"kind": "frame_height", "frame": ELBOW, "params": {"hieght": 1.0}},
     r"^ik\.tasks\[0\]\.params\.hieght: unknown field; ik\.tasks\[0\]\.params has \['height'\]"),
    ({"kind": "frame_height", "frame": ELBOW, "params": {"height": 11.0}},
     r"^ik\.tasks\[0\]\.params\.height: must be a finite number in \[-10, 10\] m, got 11"),
    ({"kind": "frame_height", "name": "torso", "frame": ELBOW},
     r"^ik\.tasks\[0\]\.name: the IK already has a task named 'torso'"),
])
def test_a_bad_task_entry_is_a_config_error_naming_the_field(robot, entry, match):
    with pytest.raises(ConfigError, match=match):
        WholeBodyIK(robot, with_tasks(entry), DT, robot.q_nominal)


def test_two_tasks_of_one_kind_need_names(robot):
    with pytest.raises(ConfigError, match=r"^ik\.tasks\[1\]\.name: the IK already has a task named 'frame_height'"):
        build_tasks(with_tasks({"kind": "frame_height", "frame": ELBOW}, {"kind": "frame_height", "frame": ELBOW}),
                    robot)


@pytest.mark.parametrize("yaml,match", [
    ("ik: {tasks: [{kind: frame_height, weight: -1}]}", r"^ik\.tasks\[0\]\.weight: must be a finite number in \[0, "
                                                         r"1e8\], got -1"),
    ("ik: {tasks: [{kind: frame_height, gain: .nan}]}", r"^ik\.tasks\[0\]\.gain: must be a finite number"),
    ("ik: {tasks: [{kind: frame_height, params: {height: tall}}]}", r"^ik\.tasks\[0\]\.params\.height: expected a "
                                                                     r"number, got 'tall'"),
    ("ik: {tasks: [{kind: frame_height, bogus: 1}]}", r"^ik\.tasks\[0\]\.bogus: unknown field"),
])
def test_a_bad_task_entry_in_a_scenario_is_named_by_its_yaml_path(yaml, match):
    with pytest.raises(ConfigError, match=match):
        load_scenario(data=yaml)
