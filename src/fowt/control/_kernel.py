"""Compiled (numba) versions of the baseline controller's pure step functions and of the torsional drivetrain's
held-torque step (:func:`fowt.control.drivetrain.torsional_step`), for fused coupled steps.

:func:`baseline_update` and :func:`torque_law_scalar` are the very functions of :mod:`fowt.control.baseline`
(same code object, compiled with numba, the torque law bound to its compiled version), so a compiled caller
computes the same bits as :meth:`fowt.control.baseline.BaselineController.step`.
"""

from __future__ import annotations

import types
from collections import namedtuple

from fowt._jit import kernel
from fowt.control import baseline as _b
from fowt.control import drivetrain as _d

torque_law_scalar = kernel(_b.torque_law_scalar, error_model="numpy")
_g = dict(_b.__dict__)
_g["torque_law_scalar"] = torque_law_scalar
baseline_update = kernel(types.FunctionType(_b.baseline_update.__code__, _g, "baseline_update",
                                            _b.baseline_update.__defaults__), error_model="numpy")

torsional_step = kernel(_d.torsional_step, error_model="numpy")

#: the controller's and drivetrain's arrays as one record for the fused coupled step
#: (fowt.coupling._step_kernel): the baseline controller's kernel constants
#: (:func:`fowt.control.baseline.kernel_constants`), the torsional drivetrain's held-torque step matrix
#: [Phi | Gamma] (4, 6; :meth:`fowt.control.drivetrain.TorsionalDrivetrain.step_matrix`) and its scratch (2, 4)
ControlArrays = namedtuple("ControlArrays", ("constants", "drivetrain_step", "drivetrain_work"))

__all__ = ["ControlArrays", "baseline_update", "torque_law_scalar", "torsional_step"]
