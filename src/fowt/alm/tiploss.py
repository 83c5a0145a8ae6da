"""Tip- and hub-loss factors for blade-element and actuator-line models.

All functions take the local radius ``r`` (m), the inflow angle ``phi`` (rad) and return a factor in [0, 1],
broadcasting over arrays. ``|sin(phi)|`` is used so reversed flow does not flip the sign; the factor is
clipped away from exactly zero only inside the BEM solve (where it divides), never here.

Which factor applies is the enum :class:`TipLoss` and its one rule :func:`actuator_tip_loss` (plain data of a case,
defined in :mod:`fowt.cases.tiploss` and re-exported here).
"""

from __future__ import annotations

import numpy as np

from fowt.cases.tiploss import BEM_DEFAULT, FACTORS, TipLoss, actuator_tip_loss

_TINY = 1e-12


def _prandtl(f: np.ndarray) -> np.ndarray:
    return 2.0 / np.pi * np.arccos(np.clip(np.exp(-np.maximum(f, 0.0)), 0.0, 1.0))


def tip_loss_prandtl(r, phi, n_blades: int, tip_radius: float) -> np.ndarray:
    """Prandtl tip loss F = 2/pi acos(exp(-B (R - r) / (2 r |sin phi|))) (Glauert 1935; Hansen 2008 eq. 6.35)."""
    r = np.asarray(r, dtype=float)
    f = n_blades * (tip_radius - r) / (2.0 * np.maximum(r, _TINY) * np.maximum(np.abs(np.sin(phi)), _TINY))
    return _prandtl(f)


def hub_loss_prandtl(r, phi, n_blades: int, hub_radius: float) -> np.ndarray:
    """Prandtl hub loss F = 2/pi acos(exp(-B (r - R_hub) / (2 R_hub |sin phi|))) (Moriarty & Hansen 2005,
    AeroDyn theory manual eq. 19). Returns 1 for a zero hub radius."""
    r = np.asarray(r, dtype=float)
    if hub_radius <= 0:
        return np.ones(np.broadcast(r, phi).shape)
    f = n_blades * (r - hub_radius) / (2.0 * hub_radius * np.maximum(np.abs(np.sin(phi)), _TINY))
    return _prandtl(f)


def shen_g(n_blades: int, tsr) -> np.ndarray:
    """Shen et al. (2005) coefficient g = exp(-c1 (B lambda - c2)) + 0.1 with c1 = 0.125, c2 = 21."""
    return np.exp(-0.125 * (n_blades * np.asarray(tsr, dtype=float) - 21.0)) + 0.1


def tip_loss_shen(r, phi, n_blades: int, tip_radius: float, tsr) -> np.ndarray:
    """Shen et al. (2005, Wind Energy 8:457) tip correction of the force coefficients,
    F1 = 2/pi acos(exp(-g B (R - r) / (2 r |sin phi|))), g = exp(-0.125 (B lambda - 21)) + 0.1.

    Unlike Prandtl's factor (which corrects the induction), F1 multiplies Cl and Cd so that the loads go to zero
    at the tip; it tends to 1 inboard and to 0 at r = R.
    """
    r = np.asarray(r, dtype=float)
    g = shen_g(n_blades, tsr)
    f = g * n_blades * (tip_radius - r) / (2.0 * np.maximum(r, _TINY)
                                            * np.maximum(np.abs(np.sin(phi)), _TINY))
    return _prandtl(f)


__all__ = ["BEM_DEFAULT", "FACTORS", "TipLoss", "actuator_tip_loss", "hub_loss_prandtl", "shen_g", "tip_loss_prandtl",
           "tip_loss_shen"]
