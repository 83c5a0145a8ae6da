"""Compiled (numba) versions of the baseline controller's pure step functions, for fused coupled steps.

:func:`baseline_update` and :func:`torque_law_scalar` are the very functions of :mod:`fowt.control.baseline`
(same code object, compiled with numba, the torque law bound to its compiled version), so a compiled caller
computes the same bits as :meth:`fowt.control.baseline.BaselineController.step`.
"""

from __future__ import annotations

import types

from fowt.control import baseline as _b

try:
    import numba
except ImportError:  # pragma: no cover
    numba = None

AVAILABLE = numba is not None

if AVAILABLE:
    _opts = dict(cache=True, fastmath=False, error_model="numpy")
    torque_law_scalar = numba.njit(**_opts)(_b.torque_law_scalar)
    _g = dict(_b.__dict__)
    _g["torque_law_scalar"] = torque_law_scalar
    baseline_update = numba.njit(**_opts)(types.FunctionType(
        _b.baseline_update.__code__, _g, "baseline_update", _b.baseline_update.__defaults__))
else:  # pragma: no cover
    torque_law_scalar = baseline_update = None

__all__ = ["AVAILABLE", "baseline_update", "torque_law_scalar"]
