"""Reduced robot models to verify the stabilizer on, before (and beside) the humanoid.

``LipmZmpLagPlant``: the LIPM with external forces (4) whose foot ZMP follows the command through the first-order lag
(15), z_dot^a = rho (z^c - z^a). Its DCM obeys (13a)/(14) exactly, so it is also the DCM error model (14)-(15) of
section V-B. Discretised exactly (zero-order hold of z^c and of the hand wrenches over its step), so nothing but the
sampling of the controller separates it from the continuous-time closed loop.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from lomanip.dynamics import dcm, omega as lipm_omega, zmp_scale_offset_arrays
from lomanip.layouts import pack_hand_wrenches, unpack_hand_wrenches
from lomanip.systems.block import Block


class LipmZmpLagPlant(Block):
    """State: the CoM ``com`` (x, y), its velocity ``com_vel``, the foot ZMP ``zmp``. Inputs ``zmp_command`` 2,
    ``hand_wrenches`` 18 (world, as the ST's). Outputs ``com`` 3 (z = CoM height), ``com_vel`` 3, ``zmp`` 2, ``dcm``
    2."""

    def __init__(self, mass: float, com_height: float, rho: float, dt: float, com0=(0.0, 0.0), com_vel0=(0.0, 0.0),
                 zmp0=(0.0, 0.0)):
        super().__init__()
        self._mass, self._h, self._rho, self._dt = mass, com_height, rho, dt
        self._omega = lipm_omega(com_height)
        self.declare(inputs={"zmp_command": 2, "hand_wrenches": 18},
                     state={"com": com0, "com_vel": com_vel0, "zmp": zmp0},
                     outputs={"com": 3, "com_vel": 3, "zmp": 2, "dcm": 2}, period=dt, depends=("state",),
                     views={"inputs": "array", "state": "array", "outputs": "array"})
        self._cache: dict[float, tuple[np.ndarray, np.ndarray]] = {}

    @property
    def omega(self) -> float:
        return self._omega

    def _discrete(self, kappa: float):
        """Exact ZOH discretisation of d/dt [c, dc, z] = A [c, dc, z] + B [z^c, gamma] (per axis)."""
        key = round(kappa, 12)
        if key not in self._cache:
            w2, rho = self._omega**2, self._rho
            A = np.array([[0.0, 1.0, 0.0], [w2, 0.0, -w2 * kappa], [0.0, 0.0, -rho]])  # (4), (15)
            B = np.array([[0.0, 0.0], [0.0, w2], [rho, 0.0]])
            M = np.zeros((5, 5))
            M[:3, :3], M[:3, 3:] = A, B
            E = scipy.linalg.expm(M * self._dt)
            self._cache[key] = (E[:3, :3], E[:3, 3:])
        return self._cache[key]

    def update(self, context, u, x, x_next):
        p, n, f = unpack_hand_wrenches(u.hand_wrenches)
        kappa, gamma = zmp_scale_offset_arrays(self._mass, p, f, n, 0.0)
        Phi, Gam = self._discrete(float(kappa))
        now = np.stack([x.com, x.com_vel, x.zmp])  # rows c, dc, z; columns x, y
        x_next.com, x_next.com_vel, x_next.zmp = Phi @ now + Gam @ np.stack([u.zmp_command, gamma])

    def calc(self, context, u, x, y):
        y.com = (*x.com, self._h)
        y.com_vel = (*x.com_vel, 0.0)
        y.zmp = x.zmp
        y.dcm = dcm(x.com, x.com_vel, self._omega)


class HandWrenchSource(Block):
    """Hand wrenches (18: per hand position, moment, force; world) from a function of time ``fn(t) -> (positions (2,
    3), moments (2, 3), forces (2, 3))``, sampled on demand."""

    def __init__(self, fn):
        super().__init__()
        self._fn = fn
        self.declare(outputs={"hand_wrenches": 18}, depends=("time",), views={"outputs": "array"})

    def calc(self, context, u, x, y):
        y.hand_wrenches = pack_hand_wrenches(*self._fn(context.get_time()))
