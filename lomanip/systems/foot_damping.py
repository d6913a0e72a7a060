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

import numpy as np
from pydrake.systems.framework import LeafSystem

from lomanip.config.controller import FootDampingConfig
from lomanip.dcm_control import decay_factor, low_pass_step
from lomanip.spatial import clamp, rotation_rpy, rpy_from_rotation
from lomanip.systems.bundle import declare_bundle

FEET = ("left", "right")


def damping_step(cfg: FootDampingConfig, dt: float, corr: np.ndarray, contact, desired, measured) -> tuple:
    """One tick of the damping laws. ``corr`` = [roll_L, pitch_L, roll_R, pitch_R, z_L, z_R]; ``desired``,
    ``measured`` (2, 6) sole-frame wrenches. Returns (new corrections, their rates (6)): new = corr + dt rate, also
    where a bound (``max_angle``, ``max_height_offset``) holds a correction, so that the velocity command is the pose
    command's derivative."""
    rate = np.zeros(6)
    for i in range(2):
        if contact[i]:
            err = measured[i, :2] - desired[i, :2]  # tau^a - tau^d about the sole x, y axes
            w = cfg.cop_admittance * err
            if cfg.angle_leak_period > 0.0:
                w -= corr[2 * i : 2 * i + 2] / cfg.angle_leak_period
            rate[2 * i : 2 * i + 2] = clamp(w, -cfg.max_angular_velocity, cfg.max_angular_velocity)
    if contact[0] and contact[1]:
        force_err = (desired[0, 5] - desired[1, 5]) - (measured[0, 5] - measured[1, 5])
        rel = -cfg.dfz_admittance * force_err - cfg.dfz_damping * (corr[4] - corr[5])
        mean = -cfg.vdc_frequency * 0.5 * (corr[4] + corr[5])
        rate[4], rate[5] = mean + 0.5 * rel, mean - 0.5 * rel
    else:
        for i in range(2):
            if contact[i]:
                rate[4 + i] = -cfg.vdc_frequency * corr[4 + i]
    free = corr + dt * rate
    new = free.copy()
    new[:4] = clamp(free[:4], -cfg.max_angle, cfg.max_angle)
    new[4:] = clamp(free[4:], -cfg.max_height_offset, cfg.max_height_offset)
    held = new != free
    if held.any():  # a bound holds these corrections: their rate is the step they really made (0 once at the bound)
        rate[held] = (new[held] - corr[held]) / dt
    for i in range(2):
        if not contact[i]:  # a swing foot is not damped; what stance left on it fades out (no jump at lift-off)
            sl = [2 * i, 2 * i + 1, 4 + i]
            new[sl] = decay_factor(dt, cfg.release_period) * corr[sl]  # exact: the same fade at every period
            rate[sl] = (new[sl] - corr[sl]) / dt if cfg.release_period > 0.0 else 0.0
    return new, rate


class FootDampingControl(LeafSystem):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ()
    LOGGED_FULL = ("corrections",)

    def __init__(self, cfg: FootDampingConfig, dt: float):
        super().__init__()
        cfg.validate("damping")
        self.cfg, self._dt = cfg, dt
        self._pose = [self.DeclareVectorInputPort(f"{f}_foot_pose", 6) for f in FEET]
        self._vel = [self.DeclareVectorInputPort(f"{f}_foot_velocity", 6) for f in FEET]
        self._contact = self.DeclareVectorInputPort("contact_phase", 2)
        self._desired = [self.DeclareVectorInputPort(f"{f}_foot_wrench_desired", 6) for f in FEET]
        self._measured = [self.DeclareVectorInputPort(f"{f}_foot_wrench_measured", 6) for f in FEET]
        self._corr = self.DeclareDiscreteState(6)
        self._filt = self.DeclareDiscreteState(12)
        self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)
        self._measured_buf, self._desired_buf = np.zeros((2, 6)), np.zeros((2, 6))
        sizes = {f"{f}_foot_pose_command": 6 for f in FEET}
        sizes |= {f"{f}_foot_velocity_command": 6 for f in FEET}
        sizes["corrections"] = 6
        sizes["filtered_wrenches"] = 12  # the state the tick's update keeps, with the corrections
        # the outputs are this tick's step from this tick's wrenches (no extra tick of latency into the IK)
        prereq = {self.discrete_state_ticket(self._corr), self.discrete_state_ticket(self._filt),
                  self.all_input_ports_ticket()}
        self._layout, self._bundle = declare_bundle(self, sizes, self._calc_bundle, prereq)

    def _update(self, context, discrete_state):
        out = self._bundle.Eval(context)
        discrete_state.get_mutable_vector(self._corr).get_mutable_value()[:] = out[self._layout["corrections"]]
        discrete_state.get_mutable_vector(self._filt).get_mutable_value()[:] = out[self._layout["filtered_wrenches"]]

    def _calc_bundle(self, context, output):
        cfg = self.cfg
        contact = self._contact.Eval(context) > 0.5
        filt = context.get_discrete_state(self._filt).get_value().reshape(2, 6)
        measured, desired = self._measured_buf, self._desired_buf
        for i in range(2):
            measured[i] = self._measured[i].Eval(context)
            desired[i] = self._desired[i].Eval(context)
        filt = low_pass_step(filt, measured, self._dt, cfg.wrench_filter_period)
        corr, rate = damping_step(cfg, self._dt, context.get_discrete_state(self._corr).get_value(), contact,
                                  desired, filt)
        out = output.get_mutable_value()
        lay = self._layout
        for i, f in enumerate(FEET):
            ref = self._pose[i].Eval(context)
            R_ref = rotation_rpy(ref[3:])
            pose = out[lay[f"{f}_foot_pose_command"]]  # a view into the bundle
            pose[:3] = ref[:3]
            pose[2] += corr[4 + i]
            if corr[2 * i] == 0.0 and corr[2 * i + 1] == 0.0:
                pose[3:] = ref[3:]
            else:  # tilt about the sole's own x, y axes
                pose[3:] = rpy_from_rotation(R_ref @ rotation_rpy((corr[2 * i], corr[2 * i + 1], 0.0)))
            vel = out[lay[f"{f}_foot_velocity_command"]]  # views into the bundle
            vel[:] = self._vel[i].Eval(context)
            vel[2] += rate[4 + i]
            vel[3:] += R_ref @ np.array([rate[2 * i], rate[2 * i + 1], 0.0])
        out[lay["corrections"]] = corr
        out[lay["filtered_wrenches"]] = filt.ravel()
