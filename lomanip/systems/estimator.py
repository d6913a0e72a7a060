"""StateEstimator: what the stabilizer needs, from the plant state and the F/T sensors.

Kinematics run on the controller's own model (its own plant context, set to the measured robot state): CoM c^a,
dc^a and DCM xi^a (6). The ZMP z^a comes from the foot F/T wrenches only (as the paper's z): each loaded foot's CoP,
and the net ZMP of both feet's wrenches on the floor plane. Wrist F/T readings become hand wrenches in world at the
gripper points, and give gamma^a, kappa^a (3d)-(3f).

Inputs: ``robot_state`` (q, v of the robot), ``{left,right}_foot_ft`` 6 and ``{left,right}_hand_ft`` 6 (sensor frames).
Outputs: ``com`` 3, ``com_vel`` 3, ``dcm`` 2, ``zmp`` 2 (net, world), ``{left,right}_cop`` 2 (world),
``{left,right}_foot_wrench_sole`` 6 (ground on foot, at the sole centre, sole frame), ``foot_forces`` 2 (normal
forces), ``hand_wrenches`` 18 (world; per hand position, moment, force), ``gamma`` 2, ``kappa`` 1, ``base_pose`` 6
(xyz rpy), ``{left,right}_sole_pose`` 6.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from lomanip import dynamics
from lomanip.robot import FEET, HANDS, Jvrc
from lomanip.spatial import cross3, rpy_from_rotation
from lomanip.systems.bundle import declare_bundle

LOADED = 10.0  # N: a foot carrying less is not used for the ZMP

SIZES = {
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


class StateEstimator(LeafSystem):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("com", "dcm", "zmp", "foot_forces", "hand_wrenches", "gamma", "base_pose", "left_sole_pose",
              "right_sole_pose")
    LOGGED_FULL = ("com_vel", "left_cop", "right_cop", "kappa", "left_foot_wrench_sole", "right_foot_wrench_sole")

    def __init__(self, robot: Jvrc, omega: float):
        super().__init__()
        self.robot = robot
        plant = robot.plant
        self._plant = plant
        self._ctx = plant.CreateDefaultContext()
        self._omega = omega
        self._mass = robot.mass
        nx = plant.num_positions() + plant.num_velocities()
        self._state = self.DeclareVectorInputPort("robot_state", nx)
        self._foot = [self.DeclareVectorInputPort(f"{s}_foot_ft", 6) for s in FEET]
        self._hand = [self.DeclareVectorInputPort(f"{s}_hand_ft", 6) for s in HANDS]
        self._sole_offset = [np.asarray(robot.model.feet[s].sole_offset, float) for s in FEET]
        self._grip_offset = [np.asarray(robot.model.hands[s].gripper_offset, float) for s in HANDS]
        self._foot_frames = [robot.foot_bodies[s].body_frame() for s in FEET]
        self._hand_frames = [robot.hand_bodies[s].body_frame() for s in HANDS]
        self.layout, self._bundle = declare_bundle(self, SIZES, self._calc, {self.all_input_ports_ticket()})

    def _calc(self, context, output):
        plant, ctx = self._plant, self._ctx
        plant.SetPositionsAndVelocities(ctx, self._state.Eval(context))
        v = output.get_mutable_value()
        lay = self.layout
        com = plant.CalcCenterOfMassPositionInWorld(ctx)
        com_vel = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx)
        v[lay["com"]] = com
        v[lay["com_vel"]] = com_vel
        v[lay["dcm"]] = dynamics.dcm(com[:2], com_vel[:2], self._omega)  # (6)
        n_net = np.zeros(3)
        f_net = np.zeros(3)
        fz = np.zeros(2)
        for i, side in enumerate(FEET):
            X = self._foot_frames[i].CalcPoseInWorld(ctx)
            R, p = X.rotation().matrix(), X.translation()
            ft = self._foot[i].Eval(context)
            tau_s, f_s = ft[:3], ft[3:]
            off = self._sole_offset[i]
            tau_sole = tau_s - cross3(off, f_s)  # moment about the sole centre
            v[lay[f"{side}_foot_wrench_sole"]] = np.concatenate([tau_sole, f_s])
            f_w = R @ f_s
            p_sole = p + R @ off
            pose = v[lay[f"{side}_sole_pose"]]  # views into the bundle
            pose[:3] = p_sole
            pose[3:] = rpy_from_rotation(R)
            fz[i] = f_s[2]
            cop = v[lay[f"{side}_cop"]]
            if f_s[2] > LOADED:
                cop_local = np.array([-tau_sole[1] / f_s[2], tau_sole[0] / f_s[2], 0.0])
                cop[:] = (p_sole + R @ cop_local)[:2]
                n_net += R @ tau_s + cross3(p, f_w)
                f_net += f_w
            else:
                cop[:] = p_sole[:2]
        v[lay["foot_forces"]] = fz
        if f_net[2] > LOADED:
            v[lay["zmp"]] = dynamics.wrench_zmp(n_net, f_net)
        else:
            v[lay["zmp"]] = com[:2]
        hands = np.zeros((2, 9))
        for i in range(2):
            X = self._hand_frames[i].CalcPoseInWorld(ctx)
            R, p = X.rotation().matrix(), X.translation()
            ft = self._hand[i].Eval(context)
            off = self._grip_offset[i]
            hands[i, 0:3] = p + R @ off
            hands[i, 3:6] = R @ (ft[:3] - cross3(off, ft[3:]))  # moment about the gripper point
            hands[i, 6:9] = R @ ft[3:]
        v[lay["hand_wrenches"]] = hands.ravel()
        kappa, gamma = dynamics.zmp_scale_offset_arrays(
            self._mass, hands[:, 0:3], hands[:, 6:9], hands[:, 3:6], 0.0, check=False
        )
        v[lay["gamma"]] = gamma
        v[lay["kappa"]] = kappa
        Xb = self.robot.base_body.body_frame().CalcPoseInWorld(ctx)
        base = v[lay["base_pose"]]
        base[:3] = Xb.translation()
        base[3:] = rpy_from_rotation(Xb.rotation().matrix())
