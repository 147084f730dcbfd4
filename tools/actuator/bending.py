"""Physical bending model of one soft exo-digit segment (a pneumatic bending chamber).

Model (docs/actuator.md):
  * constant curvature: a segment of length L bent by q has curvature q / L;
  * an inextensible bottom layer (the strain-limiting layer) is the neutral surface, so a
    fibre at height y above it stretches by lambda(y) = 1 + q y / L;
  * the walls are incompressible third-order Yeoh rubber in uniaxial tension/compression:
    W = C10 (I1-3) + C20 (I1-3)^2 + C30 (I1-3)^3, I1 = lambda^2 + 2/lambda,
    nominal stress P(lambda) = dW/dlambda = 2 (lambda - lambda^-2) dW/dI1;
  * a rectangular chamber, inner width w, inner height h, wall thickness t: two side walls
    (width t, 0 <= y <= h) and a roof (width w + 2t, h <= y <= h + t).
The elastic moment about the neutral layer is M(q) = integral of b(y) P(lambda(y)) y dy (the
strain energy is L * integral b W dy and d lambda / d q = y / L). The pressure does work
p dV/dq = p * integral over the chamber of y dA = p * w h^2 / 2: that first moment is r_p A_p of
Eq. 9 and it does not depend on q, which is why B_R is constant. Eq. 10's tau_s is the torque
the rubber puts on the joint: tau_s(q) = -M(q) (it opposes bending).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Yeoh:
    c10_pa: float
    c20_pa: float
    c30_pa: float

    def nominal_stress(self, lam: np.ndarray) -> np.ndarray:
        i1m3 = lam**2 + 2.0 / lam - 3.0
        dw_di1 = self.c10_pa + 2.0 * self.c20_pa * i1m3 + 3.0 * self.c30_pa * i1m3**2
        return 2.0 * (lam - lam**-2) * dw_di1


@dataclass(frozen=True)
class Chamber:
    length_m: float       # soft segment length L (along the inextensible layer)
    width_m: float        # inner chamber width w
    height_m: float       # inner chamber height h
    wall_m: float         # wall thickness t

    def rp_ap_m3(self) -> float:
        """First moment of the chamber cross-section about the inextensible layer."""
        return self.width_m * self.height_m**2 / 2.0

    def wall_strips(self):
        """(y0, y1, width) strips of rubber that stretch when the segment bends."""
        return [(0.0, self.height_m, 2.0 * self.wall_m),
                (self.height_m, self.height_m + self.wall_m, self.width_m + 2.0 * self.wall_m)]


_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(24)


def elastic_moment_nm(chamber: Chamber, rubber: Yeoh, q_rad: np.ndarray) -> np.ndarray:
    """M(q): moment of the stretched walls about the neutral layer, N·m (positive resists q > 0)."""
    q = np.atleast_1d(np.asarray(q_rad, dtype=float))
    total = np.zeros_like(q)
    for y0, y1, width in chamber.wall_strips():
        y = 0.5 * (y1 - y0) * _GAUSS_X + 0.5 * (y1 + y0)      # Gauss points in the strip
        w = 0.5 * (y1 - y0) * _GAUSS_W
        lam = 1.0 + np.outer(q, y) / chamber.length_m
        if np.any(lam <= 0.0):
            raise ValueError("bending beyond the model: a fibre would be compressed to zero length")
        total += (rubber.nominal_stress(lam) * y * width * w).sum(axis=1)
    return total


def soft_torque_nm(chamber: Chamber, rubber: Yeoh, q_rad: np.ndarray) -> np.ndarray:
    """tau_s(q) of Eq. 10/11: the torque of the rubber on the joint."""
    return -elastic_moment_nm(chamber, rubber, q_rad)
