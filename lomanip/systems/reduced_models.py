"""Reduced robot models to verify the stabilizer on, before (and beside) the humanoid.

``LipmZmpLagPlant``: the LIPM with external forces (4) whose foot ZMP follows the command through the first-order lag
(15), z_dot^a = rho (z^c - z^a). Its DCM obeys (13a)/(14) exactly, so it is also the DCM error model (14)-(15) of
section V-B. Discretised exactly (zero-order hold of z^c and of the hand wrenches over its step), so nothing but the
sampling of the controller separates it from the continuous-time closed loop.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from pydrake.systems.framework import BasicVector, LeafSystem

from lomanip.dynamics import dcm, omega as lipm_omega, zmp_scale_offset_arrays
from lomanip.layouts import unpack_hand_wrenches


class LipmZmpLagPlant(LeafSystem):
    """State [c_x, c_y, dc_x, dc_y, z_x, z_y]. Inputs ``zmp_command`` 2, ``hand_wrenches`` 18 (world, as the ST's).
    Outputs ``com`` 3 (z = CoM height), ``com_vel`` 3, ``zmp`` 2, ``dcm`` 2."""

    def __init__(self, mass: float, com_height: float, rho: float, dt: float, com0=(0.0, 0.0), com_vel0=(0.0, 0.0),
                 zmp0=(0.0, 0.0)):
        super().__init__()
        self._mass, self._h, self._rho, self._dt = mass, com_height, rho, dt
        self._omega = lipm_omega(com_height)
        self._zc = self.DeclareVectorInputPort("zmp_command", 2)
        self._wrench = self.DeclareVectorInputPort("hand_wrenches", 18)
        x0 = np.concatenate([com0, com_vel0, zmp0]).astype(float)
        self._x = self.DeclareDiscreteState(BasicVector(x0))
        self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)
        state = {self.discrete_state_ticket(self._x)}
        self.DeclareVectorOutputPort("com", 3, self._calc_com, prerequisites_of_calc=state)
        self.DeclareVectorOutputPort("com_vel", 3, self._calc_com_vel, prerequisites_of_calc=state)
        self.DeclareVectorOutputPort("zmp", 2, self._calc_zmp, prerequisites_of_calc=state)
        self.DeclareVectorOutputPort("dcm", 2, self._calc_dcm, prerequisites_of_calc=state)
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

    def _update(self, context, discrete_state):
        p, n, f = unpack_hand_wrenches(self._wrench.Eval(context))
        kappa, gamma = zmp_scale_offset_arrays(self._mass, p, f, n, 0.0)
        Phi, Gam = self._discrete(float(kappa))
        x = context.get_discrete_state(self._x).get_value().reshape(3, 2)  # rows c, dc, z; columns x, y
        u = np.stack([self._zc.Eval(context), gamma])  # rows z^c, gamma
        discrete_state.get_mutable_vector(self._x).get_mutable_value()[:] = (Phi @ x + Gam @ u).ravel()

    def _xs(self, context):
        return context.get_discrete_state(self._x).get_value().reshape(3, 2)

    def _calc_com(self, context, output):
        output.get_mutable_value()[:] = (*self._xs(context)[0], self._h)

    def _calc_com_vel(self, context, output):
        output.get_mutable_value()[:] = (*self._xs(context)[1], 0.0)

    def _calc_zmp(self, context, output):
        output.get_mutable_value()[:] = self._xs(context)[2]

    def _calc_dcm(self, context, output):
        x = self._xs(context)
        output.get_mutable_value()[:] = dcm(x[0], x[1], self._omega)


class HandWrenchSource(LeafSystem):
    """Hand wrenches (18: per hand position, moment, force; world) from a function of time ``fn(t) -> (positions (2,
    3), moments (2, 3), forces (2, 3))``, sampled on demand."""

    def __init__(self, fn):
        super().__init__()
        self._fn = fn
        self.DeclareVectorOutputPort("hand_wrenches", 18, self._calc, prerequisites_of_calc={self.time_ticket()})

    def _calc(self, context, output):
        p, n, f = self._fn(context.get_time())
        v = output.get_mutable_value().reshape(2, 9)
        v[:, 0:3], v[:, 3:6], v[:, 6:9] = p, n, f
