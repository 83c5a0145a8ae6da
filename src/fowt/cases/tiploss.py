"""The tip-loss choice (:class:`TipLoss`) and its one rule (:func:`actuator_tip_loss`).

Plain data of a case (``aero.tip_loss``), used by the physics packages: :mod:`fowt.alm` re-exports both (the
factors themselves are :mod:`fowt.alm.tiploss`). It lives here, on the inputs floor, so that the case schema can
parse the file's string into the enum without importing a physics package (docs/architecture.md, the floors).

Every tip-loss argument defaults to :attr:`TipLoss.AUTO` (a case's ``aero.tip_loss``,
:class:`fowt.alm.line.ActuatorLine`, :class:`fowt.coupling.components.ActuatorRotor`), which
:func:`actuator_tip_loss` resolves for its context; the steady BEM rotor (:mod:`fowt.alm.bem`, ``fowt bem``) has
Prandtl's factor in its momentum balance by default (:data:`BEM_DEFAULT`).
"""

from __future__ import annotations

import difflib
import enum

from fowt.errors import InputError


class TipLoss(enum.Enum):
    """Tip-loss factor: on the actuator line's forces, or in the BEM rotor's momentum balance.

    AUTO: chosen by :func:`actuator_tip_loss` (none with a filtered lifting-line correction or with the engineering
    model's BEM induction, Shen's with Prandtl's hub factor otherwise); NONE: no factor; PRANDTL: Prandtl's factor
    (Glauert 1935); SHEN: Shen et al. (2005, Wind Energy 8:457) on the force coefficients (in the BEM rotor on top
    of Prandtl's factor in the momentum balance). The value is the string of case files and the command line.
    """

    AUTO = "auto"
    SHEN = "shen"
    PRANDTL = "prandtl"
    NONE = "none"

    @classmethod
    def parse(cls, value, *, field: str = "tip_loss", file: str | None = None,
              allowed: tuple[TipLoss, ...] | None = None) -> TipLoss:
        """The member whose string is ``value`` (from a file or the command line); InputError naming ``field``,
        the value and the allowed strings otherwise. ``allowed``: the members this context takes (default all)."""
        allowed = tuple(cls) if allowed is None else tuple(allowed)
        names = [m.value for m in allowed]
        if isinstance(value, str) and value in names:
            return cls(value)
        near = difflib.get_close_matches(str(value), names, n=1)
        raise InputError(field, value, f"one of {', '.join(names)}", file=file,
                         hint=f"did you mean '{near[0]}'?" if near else "")

    @classmethod
    def check(cls, value, *, field: str = "tip_loss", allowed: tuple[TipLoss, ...] | None = None) -> TipLoss:
        """``value`` itself when it is one of the ``allowed`` members (default all); InputError otherwise (a
        string is parsed where it is read, with :meth:`parse`)."""
        allowed = tuple(cls) if allowed is None else tuple(allowed)
        if isinstance(value, cls) and value in allowed:
            return value
        raise InputError(field, value, f"one of {', '.join(f'TipLoss.{m.name}' for m in allowed)} "
                         "(fowt.alm.TipLoss; TipLoss.parse reads the strings of files)")


#: the members the actuator line and the BEM rotor take (AUTO resolved by :func:`actuator_tip_loss` first)
FACTORS = (TipLoss.SHEN, TipLoss.PRANDTL, TipLoss.NONE)

#: the steady BEM rotor's default: Prandtl's factor in the momentum balance (``fowt bem --tip-loss prandtl``)
BEM_DEFAULT = TipLoss.PRANDTL


def actuator_tip_loss(requested: TipLoss, corrected: bool, *, induction: bool = False,
                      field: str = "aero.tip_loss", file: str | None = None) -> tuple[TipLoss, bool]:
    """The one tip-loss rule of the actuator line: (tip factor for :class:`fowt.alm.line.ActuatorLine`
    ``tip_loss``, hub factor on or off).

    ``induction``: the flow model is the engineering model, whose BEM induction already holds the tip and hub
    loss: no factors on the forces, whatever was requested. ``corrected``: the flow model runs the filtered
    lifting-line correction (Martinez-Tossas & Meneveau 2019), which models the trailing tip and root vortices the
    grid does not resolve; a tip or hub factor on the forces on top counts that loss twice (measured on the NREL
    5-MW, frozen inflow: FLLC alone 5.07 MW / 719 kN, FLLC + Shen 4.85 MW / 677 kN; AMR-Wind's ALM + FLLC applies
    none). Without the correction the tip vortex is smeared by the kernel, and Shen's factor (Shen et al. 2005,
    with Prandtl's hub factor) stands in for it.

    ``requested``: AUTO (the default: no factors with the correction, Shen + Prandtl hub without), NONE (no
    factors), SHEN / PRANDTL (only without the correction; with it an InputError says why and what to set)."""
    requested = TipLoss.check(requested, field=field)
    if induction:
        return TipLoss.NONE, False
    if requested is TipLoss.AUTO:
        return (TipLoss.NONE, False) if corrected else (TipLoss.SHEN, True)
    if requested is TipLoss.NONE:
        return TipLoss.NONE, False
    if corrected:
        raise InputError(field, requested.value, "'auto' or 'none' with the filtered lifting-line correction (it "
                         "models the tip vortex; a tip factor on top counts the tip loss twice), or switch the "
                         "correction off (les.yaml: fllc: false)", file=file)
    return requested, True
