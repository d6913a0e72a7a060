"""ServoTargetInterpolator: the joint servo's position targets between two controller ticks.

The DifferentialIK updates every controller period dt (2 ms) and holds, until its next update, the joint positions q of
the control robot at the *end* of its tick and their velocities v. The plant (time step h, 1 ms) runs its PD actuators
with the desired state it reads at the start of each of its steps, and Drake's discrete solver applies the PD law at
the step's end (implicitly). Held as they are, the targets are then alternately one plant step late (the step that
starts on a tick boundary still reads the previous tick's q, the configuration of that very instant) and on time (the
next step reads the new q): a PD torque that alternates by Kp v h from one plant step to the next. The controller
samples the F/T readings once per tick, always on the same phase of that ripple of the foot forces, so while walking
the ripple aliases into a forward bias of the measured ZMP (tests/test_servo.py measures both, with and without this
block). Real servo amplifiers interpolate their targets between controller updates; so does this block: the target
of the plant step starting at t is the held q moved along the held v to the end of that step,

    q_d = q + v (t + h - T),   v_d = v,

where T is the time q belongs to: the next tick boundary at or after t (t itself when t is on a boundary, since the
IK's update at t is not yet visible to the plant step starting at t).

Input ``desired_state`` (q, v of the actuated joints, from the IK); output ``desired_state`` (to the plant).
"""

from __future__ import annotations

import math

from lomanip.systems.block import Block


class ServoTargetInterpolator(Block):
    def __init__(self, num_joints: int, controller_period: float, plant_time_step: float):
        super().__init__()
        if not controller_period > 0.0 or not plant_time_step > 0.0:
            raise ValueError("ServoTargetInterpolator: controller_period and plant_time_step must be > 0, got "
                             f"{controller_period}, {plant_time_step}")
        ratio = controller_period / plant_time_step
        if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(f"ServoTargetInterpolator: plant_time_step {plant_time_step} must divide the controller "
                             f"period {controller_period}")
        self._n, self._dt, self._h = num_joints, controller_period, plant_time_step
        self.declare(inputs={"desired_state": 2 * num_joints}, outputs={"desired_state": 2 * num_joints},
                     depends=("inputs", "time"), views={"inputs": "array", "outputs": "array"})

    def lead(self, t: float) -> float:
        """t + h - T: how far past the held configuration's time T the plant step starting at t ends."""
        T = math.ceil(t / self._dt - 1e-6) * self._dt
        return t + self._h - T

    def calc(self, context, u, x, y):
        n = self._n
        target = u.desired_state  # q, v of the joints, held over the tick
        out = y.desired_state
        out[:] = target
        out[:n] += self.lead(context.get_time()) * target[n:]
