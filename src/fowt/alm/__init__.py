"""fowt.alm: the modified actuator line and the steady BEM rotor (engineering mode).

Modules: :mod:`~fowt.alm.airfoils` (vectorised polar look-up), :mod:`~fowt.alm.blade` (blade discretisation),
:mod:`~fowt.alm.aero` (velocity triangle and blade-element forces, shared by BEM and ALM),
:mod:`~fowt.alm.tiploss` (Prandtl, Shen, hub loss), :mod:`~fowt.alm.bem` (steady BEM),
:mod:`~fowt.alm.line` (actuator points, kinematics, forces, integrals), :mod:`~fowt.alm.grids`,
:mod:`~fowt.alm.projection` and :mod:`~fowt.alm.sampling` (Gaussian spreading, trilinear / Gaussian sampling),
:mod:`~fowt.alm.pipeline` (sample -> forces -> corrections -> spread). See docs/alm.md.
"""

from fowt.alm.bem import BEMConvergenceWarning, BEMResult, bem_rotor, cp_surface
from fowt.alm.tiploss import TipLoss

__all__ = ["BEMConvergenceWarning", "BEMResult", "TipLoss", "bem_rotor", "cp_surface"]
