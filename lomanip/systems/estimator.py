"""StateEstimator: what the stabilizer needs, from the plant state and the F/T sensors.

Kinematics run on the controller's own model (its own plant context, set to the measured robot state): CoM c^a,
dc^a and DCM xi^a (6). The ZMP z^a comes from the foot F/T wrenches only (as the paper's z): each loaded foot's CoP,
and the net ZMP of both feet's wrenches on the floor plane. Wrist F/T readings become hand wrenches in world at the
gripper points, and give gamma^a, kappa^a (3d)-(3f).

Inputs (named ports of the block, ``as_block``; one multiplexed vector for the LeafSystem): ``robot_state`` (q, v of
the robot), ``{left,right}_foot_ft`` 6 and ``{left,right}_hand_ft`` 6 (sensor frames).
Outputs: ``com`` 3, ``com_vel`` 3, ``dcm`` 2, ``zmp`` 2 (net, world), ``{left,right}_cop`` 2 (world),
``{left,right}_foot_wrench_sole`` 6 (ground on foot, at the sole centre, sole frame), ``foot_forces`` 2 (normal
forces), ``hand_wrenches`` 18 (world; per hand position, moment, force), ``gamma`` 2, ``kappa`` 1, ``base_pose`` 6
(xyz rpy), ``{left,right}_sole_pose`` 6.

The arithmetic is per float (a tick's few hundred operations cost less as Python floats than as numpy calls on
3-vectors); the kinematics are Drake's.
"""

from __future__ import annotations

from lomanip import dynamics
from lomanip.layouts import FEET, HANDS
from lomanip.robot.plant import Robot
from lomanip.spatial import angles_of_entries, cross_floats
from lomanip.systems.block import Block

LOADED = 10.0  # N: a foot carrying less is not used for the ZMP

OUTPUTS = {
    "com": 3,
    "com_vel": 3,
    "dcm": 2,
    "zmp": 2,
    "left_cop": 2,
    "right_cop": 2,
    "left_foot_wrench_sole": 6,
    "right_foot_wrench_sole": 6,
    "foot_forces": 2,
    "hand_wrenches": 18,
    "gamma": 2,
    "kappa": 1,
    "base_pose": 6,
    "left_sole_pose": 6,
    "right_sole_pose": 6,
}


def _moment_about(reading, off) -> tuple:
    """The moment of the wrench ``reading`` (torque, force about the sensor origin) about the point ``off``:
    tau - off x f (floats)."""
    cx, cy, cz = cross_floats(off, reading[3:])
    return reading[0] - cx, reading[1] - cy, reading[2] - cz


def _transform(r00, r01, r02, r10, r11, r12, r20, r21, r22, v, p=(0.0, 0.0, 0.0)) -> tuple:
    """p + R v for R given by its entries (row-major) and 3-sequences v, p (floats)."""
    v0, v1, v2 = v
    p0, p1, p2 = p
    return (p0 + r00 * v0 + r01 * v1 + r02 * v2, p1 + r10 * v0 + r11 * v1 + r12 * v2,
            p2 + r20 * v0 + r21 * v1 + r22 * v2)


class StateEstimator(Block):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("com", "dcm", "zmp", "foot_forces", "hand_wrenches", "gamma", "base_pose", "left_sole_pose",
              "right_sole_pose")
    LOGGED_FULL = ("com_vel", "left_cop", "right_cop", "kappa", "left_foot_wrench_sole", "right_foot_wrench_sole")

    def __init__(self, robot: Robot, omega: float):
        super().__init__()
        self.robot = robot
        plant = robot.plant
        self._plant = plant
        self._ctx = plant.CreateDefaultContext()
        self._omega = omega
        self._mass = robot.mass
        inputs = {"robot_state": plant.num_positions() + plant.num_velocities()}
        inputs |= {f"{s}_foot_ft": 6 for s in FEET} | {f"{s}_hand_ft": 6 for s in HANDS}
        self.declare(inputs=inputs, outputs=OUTPUTS, depends=("inputs",), views={"inputs": "array"})
        # the four F/T readings, read as one list: each one's place in it
        lay = self.input_layout
        self._readings = self.span(lay, "left_foot_ft", "right_hand_ft")
        start = self._readings.start
        within = {name: slice(lay[name].start - start, lay[name].stop - start) for name in lay}
        self._foot_ft = [within[f"{s}_foot_ft"] for s in FEET]
        self._hand_ft = [within[f"{s}_hand_ft"] for s in HANDS]
        self._sole_offset = [tuple(float(c) for c in robot.model.feet[s].sole_offset) for s in FEET]
        self._grip_offset = [tuple(float(c) for c in robot.model.hands[s].gripper_offset) for s in HANDS]
        self._foot_frames = [robot.foot_bodies[s].body_frame() for s in FEET]
        self._hand_frames = [robot.hand_bodies[s].body_frame() for s in HANDS]
        self._base_frame = robot.base_body.body_frame()

    def calc(self, context, u, x, y):
        plant, ctx = self._plant, self._ctx
        plant.SetPositionsAndVelocities(ctx, u.robot_state)
        readings = u.array[self._readings].tolist()  # (torque, force) in each sensor frame
        cx, cy, cz = plant.CalcCenterOfMassPositionInWorld(ctx).tolist()
        vx, vy, vz = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx).tolist()
        w = self._omega
        y.com = (cx, cy, cz)
        y.com_vel = (vx, vy, vz)
        y.dcm = (cx + vx / w, cy + vy / w)  # (6)
        # feet: the ground's wrench at the sole centre (sole frame), the sole pose, the CoP, the net wrench
        nx_ = ny_ = nz_ = fx_ = fy_ = fz_ = 0.0
        wrench_sole, poses, cops, fz = [], [], [], []
        for i in range(2):
            (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz), _ = (
                self._foot_frames[i].CalcPoseInWorld(ctx).GetAsMatrix4().tolist())
            R, p = (r00, r01, r02, r10, r11, r12, r20, r21, r22), (px, py, pz)
            reading = readings[self._foot_ft[i]]
            off = self._sole_offset[i]
            sx, sy, sz = _moment_about(reading, off)  # at the sole centre
            fz_i = reading[5]
            wrench_sole.append((sx, sy, sz, *reading[3:]))
            qx, qy, qz = _transform(*R, off, p)  # the sole centre in world
            poses.append((qx, qy, qz) + angles_of_entries(r00, r10, r20, r21, r22))
            fz.append(fz_i)
            if fz_i > LOADED:
                cops.append(_transform(*R, (-sy / fz_i, sx / fz_i, 0.0), (qx, qy, qz))[:2])  # the CoP
                wx, wy, wz = _transform(*R, reading[3:])
                # moment about the world origin: R tau + p x f_w
                mx, my, mz = _transform(*R, reading[:3], cross_floats(p, (wx, wy, wz)))
                nx_, ny_, nz_ = nx_ + mx, ny_ + my, nz_ + mz
                fx_, fy_, fz_ = fx_ + wx, fy_ + wy, fz_ + wz
            else:
                cops.append((qx, qy))
        y.zmp = (-ny_ / fz_, nx_ / fz_) if fz_ > LOADED else (cx, cy)  # wrench_zmp on the floor plane
        y.left_cop, y.right_cop = cops
        y.left_foot_wrench_sole, y.right_foot_wrench_sole = wrench_sole
        y.foot_forces = fz
        y.left_sole_pose, y.right_sole_pose = poses
        # hands: position of the gripper point, moment about it and force, in world
        hands = []
        for i in range(2):
            (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz), _ = (
                self._hand_frames[i].CalcPoseInWorld(ctx).GetAsMatrix4().tolist())
            reading = readings[self._hand_ft[i]]
            off = self._grip_offset[i]
            R = (r00, r01, r02, r10, r11, r12, r20, r21, r22)
            hands.append((_transform(*R, off, (px, py, pz)),  # the gripper point
                          _transform(*R, _moment_about(reading, off)),  # the moment about it
                          _transform(*R, reading[3:])))  # the force
        y.hand_wrenches = [c for p, n, f in hands for c in (*p, *n, *f)]
        kappa, gx, gy = dynamics.zmp_scale_offset_floats(self._mass, hands)  # (3d)-(3f)
        y.gamma = (gx, gy)
        y.kappa = kappa
        (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz), _ = (
            self._base_frame.CalcPoseInWorld(ctx).GetAsMatrix4().tolist())
        y.base_pose = (px, py, pz) + angles_of_entries(r00, r10, r20, r21, r22)
