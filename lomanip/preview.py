"""Preview control of the (ext-)ZMP: Murooka et al. 2021, section IV-B (after Kajita 2003 and Katayama 1985).

Pure numpy/scipy. The discrete cart-table model (10) with CoM jerk input and ext-ZMP output, the cost (11) and the
preview law (12):

    u[k] = -K_fb x[k] + sum_{j=1..N_h} K_ff[j] z_hat_ref[k+j]

The gains come from the stabilising solution P of the discrete algebraic Riccati equation with state weight C^T Q C and
input weight R. Writing A_cl = A - B K_fb and W = (R + B^T P B)^-1 B^T, the infinite-horizon optimum is

    K_fb = W P A,    K_ff[j] = W (A_cl^T)^(j-1) C^T Q   (j = 1..N_h - 1)

and, because the reference beyond the preview window is unknown, we hold it at its last previewed value: the tail
sum_{j>=N_h} (A_cl^T)^(j-1) C^T Q is summed in closed form into the last gain,

    K_ff[N_h] = W (A_cl^T)^(N_h-1) (I - A_cl^T)^-1 C^T Q.

With that choice u[k] is the exact minimiser of (11) for a reference held constant after the window
(test_preview_law_is_the_optimum_of_the_cost checks it against a brute-force least-squares solution). The gains
depend only on dt, omega, Q and R (and N_h), never on the external forces: those live in the ext-ZMP reference (9).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg


def lipm_jerk_model(dt: float, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Discrete LIPM of eq. (10): state [c, dc, ddc], input jerk, output z_hat = c - ddc / omega^2.

    Returns (A 3x3, B 3x1, C 1x3).
    """
    if dt <= 0.0:
        raise ValueError(f"dt must be > 0, got {dt}")
    if omega <= 0.0:
        raise ValueError(f"omega must be > 0, got {omega}")
    A = np.array([[1.0, dt, dt**2 / 2.0], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])  # (10a)
    B = np.array([[dt**3 / 6.0], [dt**2 / 2.0], [dt]])  # (10a)
    C = np.array([[1.0, 0.0, -1.0 / omega**2]])  # (10b)
    return A, B, C


@dataclass(frozen=True)
class PreviewGains:
    """Gains of the preview law (12). ``K_ff[j - 1]`` multiplies z_hat_ref[k + j], j = 1..N_h."""

    dt: float
    omega: float
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    P: np.ndarray
    K_fb: np.ndarray  # (3,)
    K_ff: np.ndarray  # (N_h,)

    @property
    def horizon_steps(self) -> int:
        return int(self.K_ff.shape[0])

    def input(self, x: np.ndarray, ref_window: np.ndarray) -> np.ndarray:
        """Preview law (12). ``x`` (3,) or (3, n_axes); ``ref_window`` (N_h,) or (N_h, n_axes) holding
        z_hat_ref[k+1..k+N_h]. Returns the jerk u[k] (scalar array or (n_axes,))."""
        return -self.K_fb @ x + self.K_ff @ ref_window

    def step(self, x: np.ndarray, ref_window: np.ndarray) -> np.ndarray:
        """x[k+1] = A x[k] + B u[k] with u[k] from (12); ``x`` (3,) or (3, n_axes)."""
        u = self.input(x, ref_window)
        return self.A @ x + np.multiply.outer(self.B[:, 0], u)

    def output(self, x: np.ndarray) -> np.ndarray:
        """ext-ZMP of the model state, eq. (10b)."""
        return self.C[0] @ x


def preview_gains(dt: float, omega: float, horizon: float, Q: float = 1.0, R: float = 1e-8) -> PreviewGains:
    """Infinite-horizon feedback gain K_fb and preview gains K_ff[1..N_h] of (12) for a preview window of
    ``horizon`` seconds (N_h = round(horizon / dt) samples)."""
    if Q <= 0.0:
        raise ValueError(f"preview weight Q must be > 0, got {Q}")
    if R <= 0.0:
        raise ValueError(f"preview weight R must be > 0, got {R}")
    n_h = int(round(horizon / dt))
    if n_h < 1:
        raise ValueError(f"preview horizon must hold at least one step of dt = {dt} s, got {horizon} s")
    A, B, C = lipm_jerk_model(dt, omega)
    Qx = Q * (C.T @ C)
    P = scipy.linalg.solve_discrete_are(A, B, Qx, np.array([[R]]))
    W = np.linalg.solve(R + B.T @ P @ B, B.T)  # (1, 3)
    K_fb = (W @ P @ A)[0]
    A_cl_T = (A - B @ K_fb[None, :]).T
    K_ff = np.empty(n_h)
    v = C.T[:, 0] * Q  # (A_cl^T)^(j-1) C^T Q, j = 1
    for j in range(n_h - 1):
        K_ff[j] = W[0] @ v
        v = A_cl_T @ v
    # Reference held at its last value beyond the window: sum the geometric tail into the last gain.
    K_ff[n_h - 1] = W[0] @ np.linalg.solve(np.eye(3) - A_cl_T, v)
    return PreviewGains(dt=dt, omega=omega, A=A, B=B, C=C, P=P, K_fb=K_fb, K_ff=K_ff)
