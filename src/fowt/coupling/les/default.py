"""The default LES case (``fowt run`` with no arguments): coarse OC3 case 1 on the built-in LES."""

from __future__ import annotations

#: coupling time step of the default LES case (the loop's default; 0.1 s was measured unstable with the floating
#: platform and elastic blades in the explicit loop); the flow itself steps every dx / (Omega R) ~ 0.1 s
DEFAULT_LES_DT = 0.01


#: simulated time of the default LES case (s): the wake needs ~120 s to fill the box to 8.5 D behind the rotor
#: (1070 m at the wake's ~9 m/s), the time means are taken over the second half (120-240 s)
DEFAULT_LES_DURATION = 240.0


def default_les_case(duration: float = DEFAULT_LES_DURATION):
    """A coarse OC3 case 1 on the built-in LES (``fowt run`` with no arguments): rated wind 11.4 m/s with shear
    0.14, sea state 5 on the platform (the LES water surface is a fixed slip plane), controllers on, the
    OC3-Hywind spar, elastic blades (OC3 case 1's full coupling; see docs/les.md for the check that tip flap and
    torsion stay bounded on this LES); coupling dt = 0.01 s, the LES stepping every ~0.1 s (``flow_dt``: the
    blade tip crosses one cell per flow step, forces of that instant held over it); dx = R/8, the validated
    actuator line (line kernel, filtered lifting-line correction, no tip factor) in a box with 8.5 D of wake
    before the outlet sponge; 240 s, time means over the second half (see :class:`LESSettings`, docs/les.md)."""
    import dataclasses

    from fowt.cases.oc3 import oc3_case

    c = oc3_case(1, model="les", duration=duration)
    return dataclasses.replace(
        c, name="oc3_case1_les", dt=DEFAULT_LES_DT,
        description=c.description + "; coarse built-in LES (dx = R/8, 8.5 D of wake, single-phase air over a "
                    "fixed water surface; waves act on the platform only)",
        structure=dataclasses.replace(c.structure, elastic_blades=True),
        output=dataclasses.replace(c.output, checkpoint_every=20.0))
