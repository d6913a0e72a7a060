"""FootDampingControl: realises the desired foot wrenches by moving the feet (Kajita et al. 2010; Caron et al. 2019).

Per foot in contact (its sole frame, measured wrench low-passed):
- ankle (CoP) damping: omega_xy = A_cop (tau^a - tau^d)_xy, saturated to ``max_angular_velocity``, integrated into a
  roll/pitch correction bounded by ``max_angle``. tau is the ground's torque on the foot at the sole centre, so a measured
  CoP ahead of the desired one (tau_y^a < tau_y^d) tilts the toe up, which moves the CoP back;
- foot force difference control, in double support: the relative height of the feet moves by
  d(z_L - z_R)/dt = -A_dfz ((f_Lz^d - f_Rz^d) - (f_Lz^a - f_Rz^a)) - D_dfz (z_L - z_R): an under-loaded foot is lowered;
  the mean offset decays at ``vdc_frequency`` (vertical drift compensation); offsets bounded by ``max_height_offset``.
A swinging foot is not damped: it follows its reference, the corrections it carried at lift-off fading out with
``release_period`` (50 ms; zeroing them at once would jerk the foot off the ground), so it lands on its reference.

Inputs: ``{left,right}_foot_pose`` 6 and ``{left,right}_foot_velocity`` 6 (references, sole frames, xyz-rpy and
(v, omega) in world), ``contact_phase`` 2, ``{left,right}_foot_wrench_desired`` 6 (sole frame, from the QP),
``{left,right}_foot_wrench_measured`` 6 (sole frame, at the sole centre, ground on foot).
Outputs: ``{left,right}_foot_pose_command`` 6, ``{left,right}_foot_velocity_command`` 6, ``corrections`` 6
(roll, pitch of each foot, z offset of each foot).
State: the corrections (6) and the filtered measured wrenches (12) as of the last tick. The outputs are those of
this tick's step, computed from this tick's wrenches (the update keeps them): the sensor data of a tick reach the IK
in the same tick (no discrete stage of delay between the QP and the IK).
"""

from __future__ import annotations

from lomanip.config.controller import FootDampingConfig
from lomanip.dcm_control import decay_factor, low_pass_floats, low_pass_gain
from lomanip.spatial import angles_of_entries, rpy_entries
from lomanip.layouts import FEET
from lomanip.systems.block import Block


def damping_step(cfg: FootDampingConfig, dt: float, corr, contact, desired, measured) -> tuple[list, list]:
    """One tick of the damping laws, in float arithmetic. ``corr`` = [roll_L, pitch_L, roll_R, pitch_R, z_L, z_R];
    ``desired``, ``measured`` sole-frame wrenches, 12 floats (left then right: torque, force). Returns (new
    corrections, their rates), 6 floats each: new = corr + dt rate, also where a bound (``max_angle``,
    ``max_height_offset``) holds a correction, so that the velocity command is the pose command's derivative."""
    corr = list(corr)
    rate = [0.0] * 6
    w_max, leak = cfg.max_angular_velocity, cfg.angle_leak_period
    for i in range(2):
        if contact[i]:
            for k in range(2):  # tau^a - tau^d about the sole x, y axes
                w = cfg.cop_admittance * (measured[6 * i + k] - desired[6 * i + k])
                if leak > 0.0:
                    w -= corr[2 * i + k] / leak
                rate[2 * i + k] = min(max(w, -w_max), w_max)
    if contact[0] and contact[1]:
        force_err = (desired[5] - desired[11]) - (measured[5] - measured[11])
        rel = -cfg.dfz_admittance * force_err - cfg.dfz_damping * (corr[4] - corr[5])
        mean = -cfg.vdc_frequency * 0.5 * (corr[4] + corr[5])
        rate[4], rate[5] = mean + 0.5 * rel, mean - 0.5 * rel
    else:
        for i in range(2):
            if contact[i]:
                rate[4 + i] = -cfg.vdc_frequency * corr[4 + i]
    new = [0.0] * 6
    for k in range(6):
        bound = cfg.max_angle if k < 4 else cfg.max_height_offset
        free = corr[k] + dt * rate[k]
        new[k] = min(max(free, -bound), bound)
        if new[k] != free:  # a bound holds this correction: its rate is the step it really made (0 at the bound)
            rate[k] = (new[k] - corr[k]) / dt
    fade = decay_factor(dt, cfg.release_period)  # exact: the same fade at every period
    for i in range(2):
        if not contact[i]:  # a swing foot is not damped; what stance left on it fades out (no jump at lift-off)
            for k in (2 * i, 2 * i + 1, 4 + i):
                new[k] = fade * corr[k]
                rate[k] = (new[k] - corr[k]) / dt if cfg.release_period > 0.0 else 0.0
    return new, rate


class FootDampingControl(Block):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ()
    LOGGED_FULL = ("corrections",)

    def __init__(self, cfg: FootDampingConfig, dt: float):
        super().__init__()
        cfg.validate("damping")
        self.cfg, self._dt = cfg, dt
        self._a = low_pass_gain(dt, cfg.wrench_filter_period)
        inputs = {f"{f}_foot_pose": 6 for f in FEET} | {f"{f}_foot_velocity": 6 for f in FEET}
        inputs |= {"contact_phase": 2} | {f"{f}_foot_wrench_desired": 6 for f in FEET}
        inputs |= {f"{f}_foot_wrench_measured": 6 for f in FEET}
        outputs = {f"{f}_foot_pose_command": 6 for f in FEET} | {f"{f}_foot_velocity_command": 6 for f in FEET}
        # the state the tick's update keeps: the corrections and the measured wrenches' low-pass
        outputs |= {"corrections": 6, "filtered_wrenches": 12}
        # the outputs are this tick's step from this tick's wrenches (no extra tick of latency into the IK)
        self.declare(inputs=inputs, outputs=outputs, state={"corrections": 6, "filtered_wrenches": 12}, period=dt,
                     update_reads=())

    def update(self, context, u, x, x_next):
        y = self.outputs_of(context)
        x_next.corrections = y.corrections
        x_next.filtered_wrenches = y.filtered_wrenches

    def calc(self, context, u, x, y):
        contact = (u.contact_phase[0] > 0.5, u.contact_phase[1] > 0.5)
        desired = u.left_foot_wrench_desired + u.right_foot_wrench_desired
        measured = u.left_foot_wrench_measured + u.right_foot_wrench_measured
        # the measured wrenches' low-pass, exact over the tick
        filt = low_pass_floats(x.filtered_wrenches, measured, self._a)
        corr, rate = damping_step(self.cfg, self._dt, x.corrections, contact, desired, filt)
        poses, vels = [], []
        for i, (ref, vel) in enumerate(((u.left_foot_pose, u.left_foot_velocity),
                                        (u.right_foot_pose, u.right_foot_velocity))):
            (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rpy_entries(ref[3:])
            roll, pitch = corr[2 * i], corr[2 * i + 1]
            if roll == 0.0 and pitch == 0.0:
                rpy = ref[3:]
            else:  # tilt about the sole's own x, y axes: the angles of R_ref T, T = Ry(pitch) Rx(roll)
                (t00, t01, t02), (t10, t11, t12), (t20, t21, t22) = rpy_entries((roll, pitch, 0.0))
                rpy = angles_of_entries(r00 * t00 + r01 * t10 + r02 * t20, r10 * t00 + r11 * t10 + r12 * t20,
                                        r20 * t00 + r21 * t10 + r22 * t20, r20 * t01 + r21 * t11 + r22 * t21,
                                        r20 * t02 + r21 * t12 + r22 * t22)
            poses.append((ref[0], ref[1], ref[2] + corr[4 + i], *rpy))
            wr, wp = rate[2 * i], rate[2 * i + 1]  # the tilt rate, in world: R_ref (wr, wp, 0)
            vels.append((vel[0], vel[1], vel[2] + rate[4 + i], vel[3] + r00 * wr + r01 * wp,
                         vel[4] + r10 * wr + r11 * wp, vel[5] + r20 * wr + r21 * wp))
        y.left_foot_pose_command, y.right_foot_pose_command = poses
        y.left_foot_velocity_command, y.right_foot_velocity_command = vels
        y.corrections = corr
        y.filtered_wrenches = filt
