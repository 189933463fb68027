"""Lubricant properties: Vogel viscosity law and pressure-viscosity coefficient.

eta(T) = A exp(B / (T + C)), T in deg C, eta in Pa s (PHYSICS.md section 3).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba


@numba.njit(cache=True)
def vogel_viscosity(T_c, A, B, C):
    """Dynamic viscosity [Pa s] at T_c [deg C]: A exp(B / (T_c + C))."""
    # Vogel (1921) equation; PHYSICS.md section 3
    return A * math.exp(B / (T_c + C))


def vogel_fit(T3, eta3):
    """Vogel coefficients (A [Pa s], B [deg C], C [deg C]) through three points.

    From ln(eta_k) = ln A + B/(T_k + C): the ratio
    r = (ln eta1 - ln eta2)/(ln eta2 - ln eta3) = (T2 - T1)(T3 + C)/((T3 - T2)(T1 + C))
    is linear in C.
    """
    (T1, T2, T3_), (e1, e2, e3) = [float(t) for t in T3], [float(e) for e in eta3]
    if not (T1 < T2 < T3_) or min(e1, e2, e3) <= 0.0:
        _config_error("lubricant.vogel_points", (T3, eta3),
                      "three increasing temperatures, positive viscosities")
    l1, l2, l3 = math.log(e1), math.log(e2), math.log(e3)
    if not (l1 > l2 > l3):
        _config_error("lubricant.vogel_points", eta3, "viscosity falling with T")
    r = (l1 - l2) / (l2 - l3)
    denom = r * (T3_ - T2) - (T2 - T1)
    if denom == 0.0:
        _config_error("lubricant.vogel_points", eta3, "points not on a Vogel curve")
    C = ((T2 - T1) * T3_ - r * (T3_ - T2) * T1) / denom
    if T1 + C <= 0.0:
        _config_error("lubricant.vogel_points", eta3, "T + C > 0 over the range")
    B = (l1 - l2) / (1.0 / (T1 + C) - 1.0 / (T2 + C))
    A = e1 * math.exp(-B / (T1 + C))
    return A, B, C


@dataclass(frozen=True)
class Lubricant:
    """A lubricant: Vogel coefficients, pressure-viscosity coefficient, density."""

    name: str
    vogel_A: float          # Pa s
    vogel_B: float          # deg C
    vogel_C: float          # deg C
    alpha_pv: float         # pressure-viscosity coefficient [1/Pa]
    density: float          # kg/m^3

    def viscosity(self, T_c):
        """Dynamic viscosity [Pa s] at T_c [deg C]."""
        return vogel_viscosity(T_c, self.vogel_A, self.vogel_B, self.vogel_C)

    def pressure_viscosity(self, T_c=None):
        """Pressure-viscosity coefficient [1/Pa] (taken constant in T)."""
        return self.alpha_pv

    def viscosity_at_pressure(self, T_c, p):
        """Barus law eta(T) exp(alpha p) [Pa s] (for checks; EHL uses G = alpha E')."""
        # Barus (1893)
        return self.viscosity(T_c) * math.exp(self.alpha_pv * p)


SPINDLE_OIL_POINTS_C = (30.0, 60.0, 100.0)
SPINDLE_OIL_POINTS_PAS = (18.6e-3, 6.3e-3, 2.4e-3)


def spindle_oil():
    """Default lubricant of the 6208 case (CASES.md B spindle oil, Vogel-fitted).

    The 6208 crown-cage case (seed 002) is oil-lubricated at 26 000 r/min without a
    named oil; a light mineral spindle oil is the usual choice at that speed and is
    the only oil with a full viscosity-temperature table in CASES.md.
    alpha_pv = 2.0e-8 1/Pa is a typical light-mineral-oil value (assumed: CASES.md
    gives none for this oil); density 870 kg/m^3 (assumed, typical).
    """
    A, B, C = vogel_fit(SPINDLE_OIL_POINTS_C, SPINDLE_OIL_POINTS_PAS)
    return Lubricant("spindle oil", A, B, C, alpha_pv=2.0e-8, density=870.0)


def _config_error(key, value, allowed):
    from cagebench.config import ConfigError  # lazy: config is another helper's

    raise ConfigError(key, value, str(allowed))


__all__ = ["vogel_viscosity", "vogel_fit", "Lubricant", "spindle_oil"]
