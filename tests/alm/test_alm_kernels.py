"""The compiled kernels (fowt.alm._kernel via fowt.alm.compiled) reproduce the vectorised numpy formulation of
fowt.alm.line / fowt.alm.bem / fowt.coupling.engineering to round-off (<= 1e-10 relative), for random but
physical states: platform pose and motion, nacelle yaw, pitch and pitch rate, elastic deflections and rates."""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("numba")

from fowt.alm import TipLoss  # noqa: E402
from fowt.alm import _kernel as K  # noqa: E402
from fowt.alm.compiled import CompiledLine, PolarTable, bem_induction  # noqa: E402
from fowt.alm.line import ActuatorLine, RotorState  # noqa: E402
from fowt.cases.presets import nrel5mw_oc3  # noqa: E402

RTOL = 1e-10
B, N_PER = 3, 50


def close(a, b, rtol=RTOL, what=""):
    """|a - b| <= rtol max|b| (round-off of a sum of terms scales with the largest term)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(float(np.max(np.abs(b))), 1e-30)
    assert a.shape == b.shape, what
    assert np.max(np.abs(a - b)) <= rtol * scale, f"{what}: {np.max(np.abs(a - b)) / scale:.3g} relative"


def random_state(rng, elastic):
    pose = rng.normal(size=6) * np.array([5.0, 2.0, 0.5, 0.03, 0.08, 0.05])
    vel = rng.normal(size=6) * np.array([1.0, 0.5, 0.3, 0.01, 0.03, 0.01])
    d = {}
    if elastic:
        for k, s in (("flap", 2.0), ("edge", 0.5), ("torsion", 0.01), ("flap_rate", 1.0), ("edge_rate", 0.3),
                     ("torsion_rate", 0.05)):
            # smooth along the span like a beam deflection, zero at the root
            x = np.linspace(0.0, 1.0, N_PER)
            d[k] = s * rng.normal(size=(B, 1)) * x ** 2 + 0.1 * s * rng.normal(size=(B, N_PER)) * x
    return dict(pose=pose, vel=vel, azimuth=float(rng.uniform(0, 2 * np.pi)), rotor_speed=float(rng.uniform(0.5, 1.3)),
                pitch=float(rng.uniform(-0.02, 0.3)), pitch_rate=float(rng.normal() * 0.05),
                nacelle_yaw=float(rng.normal() * 0.1), nacelle_yaw_rate=float(rng.normal() * 0.02), deform=d)


KIN_FIELDS = ("positions", "velocities", "velocity_positions", "axis", "e_n", "e_t", "e_b", "pitch", "torsion",
              "feather_rate", "apex", "shaft", "roots", "root_frames", "tower_top", "tower_axis", "nacelle_rotation",
              "ref")


@pytest.fixture(scope="module")
def turbine():
    return nrel5mw_oc3()


def curved(turbine):
    """The turbine with AeroDyn prebend and sweep of the aerodynamic centre (the NREL 5-MW has none): the
    pitched AC offsets, the deflected frame and the rate arm's trigonometry all come into play."""
    aero = turbine.blade_aero
    x = np.asarray(aero.span, dtype=float) / float(np.max(aero.span))
    return dataclasses.replace(turbine, blade_aero=dataclasses.replace(aero, prebend=-3.0 * x ** 2,
                                                                        sweep=0.4 * x ** 3))


@pytest.mark.parametrize("elastic", [False, True])
@pytest.mark.parametrize("tip_loss, hub_loss, variant", [(TipLoss.NONE, False, "plain"),
                                                         (TipLoss.SHEN, True, "plain"),
                                                         (TipLoss.PRANDTL, False, "plain"),
                                                         (TipLoss.SHEN, True, "curved"),
                                                         (TipLoss.NONE, False, "no_rate_offset")])
def test_compiled_kinematics_and_loads_match_numpy(turbine, elastic, tip_loss, hub_loss, variant):
    rng = np.random.default_rng(7 + 3 * elastic)
    if variant == "curved":
        line = ActuatorLine(curved(turbine), N_PER, tip_loss=tip_loss, hub_loss=hub_loss)
    elif variant == "no_rate_offset":
        line = ActuatorLine(turbine, N_PER, tip_loss=tip_loss, hub_loss=hub_loss, pitch_rate_effect=False,
                            velocity_offset=0.7)
    else:
        line = ActuatorLine(turbine, N_PER, tip_loss=tip_loss, hub_loss=hub_loss)
    fast = CompiledLine(line)
    for _ in range(3):
        s = random_state(rng, elastic)
        d = s["deform"]
        kin = fast.kinematics(s["pose"], s["vel"], s["azimuth"], s["rotor_speed"], s["pitch"], d or None,
                              pitch_rate=s["pitch_rate"], nacelle_yaw=s["nacelle_yaw"],
                              nacelle_yaw_rate=s["nacelle_yaw_rate"])
        ref = line.kinematics(RotorState(azimuth=s["azimuth"], rotor_speed=s["rotor_speed"], pitch=s["pitch"],
                                         pitch_rate=s["pitch_rate"], platform_pose=s["pose"],
                                         platform_velocity=s["vel"], nacelle_yaw=s["nacelle_yaw"],
                                         nacelle_yaw_rate=s["nacelle_yaw_rate"], **d))
        for f in KIN_FIELDS:
            close(getattr(kin, f), getattr(ref, f), what=f)
        assert kin.rotor_speed == ref.rotor_speed
        # a physical flow: sheared wind, slowed at the rotor, with some turbulence
        z = np.maximum(ref.velocity_positions[:, 2], 1.0)
        u = np.zeros((line.n_points, 3))
        u[:, 0] = 11.4 * (z / 90.0) ** 0.14 * 0.75
        u += rng.normal(size=u.shape) * 0.8
        rho, wind = 1.225, 11.4
        fast.loads(u, rho=rho, wind_speed=wind)
        pl = line.forces(ref, u, rho=rho, wind_speed=wind)
        it = line.integrals(ref, pl)
        moment = line.pitch_axis_moment(ref, pl, rho)
        force, mom = line.load_about(ref, pl, ref.ref, "all")
        close(fast.force, pl.force, what="force")
        sec = pl.sections
        for name, row in (("phi", K.SO_PHI), ("alpha", K.SO_ALPHA), ("w2", K.SO_W2), ("cl", K.SO_CL),
                          ("cd", K.SO_CD), ("cm", K.SO_CM), ("fn", K.SO_FN), ("ft", K.SO_FT),
                          ("factor", K.SO_FACTOR)):
            close(fast.so[row], getattr(sec, name), what=name)
        close(fast.so[K.SO_UA], pl.u_axial, what="u_axial")
        close(fast.so[K.SO_UT], pl.u_tangential, what="u_tangential")
        close(fast.so[K.SO_MOMENT], moment, what="pitch-axis moment")
        dr = np.tile(line.sections.dr, B)
        close(fast.flap.ravel(), sec.fn * dr, what="flap load")
        close(fast.edge.ravel(), -sec.ft * dr, what="edge load")
        close(fast.torsion_load.ravel(), moment * dr, what="torsion load")
        io = fast.io
        for name, idx in (("thrust", K.IO_THRUST), ("thrust_x", K.IO_THRUST_X), ("torque", K.IO_TORQUE),
                          ("power", K.IO_POWER), ("yaw_moment", K.IO_YAW)):
            close(io[idx], getattr(it, name), what=name)
        close(io[K.IO_TSR], pl.tsr, what="tsr")
        close(io[K.IO_LSS:K.IO_LSS + 3], it.lss_moment, what="lss")
        close(io[K.IO_ROTOR_FORCE:K.IO_ROTOR_FORCE + 3], it.rotor_force, what="rotor force")
        close(io[K.IO_TOTAL_FORCE:K.IO_TOTAL_FORCE + 3], it.total_force, what="total force")
        close(io[K.IO_OOP:K.IO_OOP + B], it.root_out_of_plane, what="root oop")
        close(io[K.IO_OOP + B:K.IO_OOP + 2 * B], it.root_in_plane, what="root ip")
        close(fast.platform_load, np.concatenate([force, mom]), what="platform load")


def test_compiled_rigid_rotation_is_omega_cross_r(turbine):
    """Analytic: platform at rest, no yaw or pitch rate -> v = Omega e_s x (x - apex) on the blades, 0 on the
    tower; the monitor point sits at apex - offset."""
    line = ActuatorLine(turbine, N_PER, tip_loss=TipLoss.NONE, hub_loss=False)
    fast = CompiledLine(line, monitor_offset=(10.0, 0.0, 0.0))
    kin = fast.kinematics(np.zeros(6), np.zeros(6), 0.4, 1.1, 0.1)
    b = line.blade
    expect = np.cross(1.1 * kin.shaft, kin.positions[b] - kin.apex)
    np.testing.assert_allclose(kin.velocities[b], expect, atol=1e-12 * np.abs(expect).max())
    assert np.all(kin.velocities[line.tower] == 0.0)
    np.testing.assert_allclose(fast.monitor, kin.apex - [10.0, 0, 0], rtol=1e-15)
    np.testing.assert_allclose(fast.hub_velocity, 0.0, atol=1e-12)


def test_compiled_kinematics_rejects_non_finite_input(turbine):
    from fowt.errors import InputError

    fast = CompiledLine(ActuatorLine(turbine, N_PER))
    with pytest.raises(InputError, match="platform_pose"):
        fast.kinematics(np.array([0, 0, np.nan, 0, 0, 0.0]), np.zeros(6), 0.0, 1.0, 0.0)
    fast.kinematics(np.zeros(6), np.zeros(6), 0.0, 1.0, 0.0)
    u = np.full((fast.n_points, 3), 10.0)
    u[5, 1] = np.inf
    with pytest.raises(InputError, match=r"u\[5\]"):
        fast.loads(u, rho=1.2, wind_speed=10.0)


def test_polar_locator_is_searchsorted(turbine):
    """The O(1) bucket locator gives the interval of searchsorted(side='right') - 1 (clipped), wraps like
    fowt.alm.airfoils.wrap_angle, and so interpolates exactly like AirfoilTable.coefficients."""
    from fowt.alm.airfoils import airfoil_table

    table = airfoil_table(turbine)
    pt = PolarTable.of(table)
    rng = np.random.default_rng(3)
    alpha = np.concatenate([rng.uniform(-7.0, 7.0, 400), pt.grid, [np.pi, -np.pi, 0.0, 3 * np.pi]])
    line = ActuatorLine(turbine, N_PER, tip_loss=TipLoss.NONE, hub_loss=False)
    fast = CompiledLine(line)
    # drive the forces kernel through alpha via pitch: simpler to check the interpolation directly on the table
    cl, cd, cm = table.coefficients(alpha, np.zeros(alpha.size, dtype=int))
    i, w = table._locate(alpha)
    for k in range(alpha.size):
        a = alpha[k]
        kk, ww = _py_locate(a, pt)
        assert kk == i[k]
        assert ww == pytest.approx(w[k], abs=1e-12)
    assert fast.table is pt


def _py_locate(alpha, pt):
    import math

    a = alpha + math.pi
    if a < 0.0 or a >= 2 * math.pi:
        a = a % (2 * math.pi)
    a -= math.pi
    k = min(max(int((a - pt.bconst[0]) * pt.bconst[1]), 0), pt.bucket.size - 1)
    i = int(pt.bucket[k])
    g = pt.grid
    while i < g.size - 1 and g[i + 1] <= a:
        i += 1
    while i > 0 and g[i] > a:
        i -= 1
    i = min(i, g.size - 2)
    return i, (a - g[i]) / (g[i + 1] - g[i])


@pytest.mark.parametrize("wind, rpm, pitch_deg, tip_loss", [(11.4, 12.1, 0.0, TipLoss.PRANDTL),
                                                             (5.0, 7.49, 0.0, TipLoss.PRANDTL),
                                                             (18.0, 12.1, 15.0, TipLoss.PRANDTL),
                                                             (8.0, 9.0, 2.0, TipLoss.SHEN),
                                                             (25.0, 12.1, 1.0, TipLoss.NONE)])
def test_compiled_bem_induction_matches_bem_rotor(turbine, wind, rpm, pitch_deg, tip_loss):
    import warnings

    from fowt.alm.airfoils import airfoil_table
    from fowt.alm.bem import BEMConvergenceWarning, bem_rotor
    from fowt.alm.blade import blade_sections

    g = turbine.geometry
    omega, pitch = rpm * np.pi / 30, np.deg2rad(pitch_deg)
    twist = 0.01 * np.sin(np.linspace(0, 3, N_PER))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BEMConvergenceWarning)
        ref = bem_rotor(turbine, wind, omega, pitch, n_sections=N_PER, twist_offset=twist, tip_loss=tip_loss)
    out = bem_induction(blade_sections(turbine, N_PER), airfoil_table(turbine), g.n_blades, g.tip_radius,
                        g.hub_radius, wind, omega, pitch, shaft_tilt=g.shaft_tilt, precone=g.precone,
                        twist_offset=twist, tip_loss=tip_loss)
    close(out[0], ref.a, what="a")
    close(out[1], ref.ap, what="a'")
    close(out[2], ref.tip_loss, what="F")
    close(out[3], ref.phi, what="phi")
    assert np.array_equal(out[4].astype(bool), ref.section_converged)
    # the rotor's scan cache (geometry-only part of the residual, evaluated once) gives the very same bits
    from fowt.alm.compiled import bem_scan_cache, section_constants

    sections = blade_sections(turbine, N_PER)
    sc = section_constants(sections, turbine.blade_aero)
    cache = bem_scan_cache(sc, g.n_blades, g.tip_radius, g.hub_radius, tip_loss=tip_loss)
    fast = bem_induction(sections, airfoil_table(turbine), g.n_blades, g.tip_radius, g.hub_radius, wind, omega,
                         pitch, shaft_tilt=g.shaft_tilt, precone=g.precone, twist_offset=twist, tip_loss=tip_loss,
                         sc=sc, cache=cache)
    assert np.array_equal(fast, out)


def test_compiled_engineering_flow_matches_numpy(turbine):
    """Shear + tower shadow + BEM induction (incl. the lag) at the blade points, the monitor point and points
    around the rotor and the tower; a subclass's own free_wind is kept."""
    from fowt.cases.case import WindSpec
    from fowt.coupling.components import ActuatorRotor
    from fowt.coupling.engineering import EngineeringFlow

    rng = np.random.default_rng(11)
    rotor = ActuatorRotor(turbine, compiled=True)
    rotor_np = ActuatorRotor(turbine, compiled=False)

    class Gusty(EngineeringFlow):
        def free_wind(self, points):
            return super().free_wind(points) * (1.0 + 0.1 * np.sin(self.time))

    for cls in (EngineeringFlow, Gusty):
        wind = WindSpec(speed=11.4, shear_exponent=0.14, tower_shadow=True)
        fa, fb = cls(wind, turbine, compiled=True), cls(wind, turbine, compiled=False)
        for step in range(4):
            s = random_state(rng, True)
            args = (s["pose"], s["vel"], s["azimuth"], s["rotor_speed"], s["pitch"], s["deform"])
            ka, kb = rotor.kinematics(*args), rotor_np.kinematics(*args)
            fa.observe(rotor.observation(ka, s["rotor_speed"], s["pitch"], s["deform"]))
            fb.observe(rotor_np.observation(kb, s["rotor_speed"], s["pitch"], s["deform"]))
            close(fa.a, fb.a, what="a")
            close(fa.ap, fb.ap, what="ap")
            extra = rng.normal(size=(60, 3)) * np.array([40.0, 40.0, 35.0]) + np.array([0.0, 0.0, 60.0])
            pa = np.concatenate([ka.velocity_points, ka.monitor[None], extra])
            pb = np.concatenate([kb.velocity_points, kb.monitor[None], extra])
            close(fa.sample(pa), fb.sample(pb), what=f"{cls.__name__} sample")
            close(fa.sample(extra), fb.sample(extra), what="off-rotor sample")
            close(fa.reference_wind(ka.alm.apex), fb.reference_wind(kb.alm.apex), what="reference wind")
            fa.advance(0.1)
            fb.advance(0.1)


def test_compiled_rotor_slot_matches_numpy(turbine):
    from fowt.coupling.components import ActuatorRotor

    rng = np.random.default_rng(5)
    for kw in ({}, {"tip_loss": TipLoss.SHEN, "hub_loss": True}):
        ra, rb = ActuatorRotor(turbine, compiled=True, **kw), ActuatorRotor(turbine, compiled=False, **kw)
        s = random_state(rng, True)
        args = (s["pose"], s["vel"], s["azimuth"], s["rotor_speed"], s["pitch"], s["deform"])
        ka, kb = ra.kinematics(*args), rb.kinematics(*args)
        close(ka.monitor, kb.monitor, what="monitor")
        close(ra.hub_velocity(ka), rb.hub_velocity(kb), rtol=1e-9, what="hub velocity")
        close(ra.gravity_in_blade_frames(ka), rb.gravity_in_blade_frames(kb), what="gravity")
        oa, ob = ra.observation(ka, s["rotor_speed"], s["pitch"], s["deform"]), \
            rb.observation(kb, s["rotor_speed"], s["pitch"], s["deform"])
        for f in ("hub", "shaft", "tower_base", "tower_top", "torsion", "blade_points"):
            close(getattr(oa, f), getattr(ob, f), what=f)
        u = np.zeros((ra.line.n_points, 3))
        u[:, 0] = 8.5
        u += rng.normal(size=u.shape)
        la = ra.loads(ka, u, s["rotor_speed"], s["pitch"], s["deform"], wind_speed=11.4)
        lb = rb.loads(kb, u, s["rotor_speed"], s["pitch"], s["deform"], wind_speed=11.4)
        for f in ("forces", "flap", "edge", "torsion", "aoa", "thrust", "torque", "power", "root_oop", "root_ip",
                  "lss_moment", "yaw_moment", "platform_load", "hub", "shaft"):
            close(getattr(la, f), getattr(lb, f), what=f)


def test_short_coupled_run_channels_match_numpy():
    """OC3 case 1 (floating, elastic blades, controllers, BEM induction with lag): 0.6 s of the coupled loop on
    the compiled and on the numpy aero path give the same channels (round-off grows slowly through the
    explicit coupling; 1e-9 of each channel's magnitude after 60 steps)."""
    from fowt.cases.oc3 import oc3_case
    from fowt.coupling.components import ActuatorRotor, build_simulation
    from fowt.coupling.engineering import EngineeringFlow

    case = oc3_case(1, duration=0.6)
    rows = {}
    for compiled in (True, False):
        old = ActuatorRotor.compiled, EngineeringFlow.compiled
        ActuatorRotor.compiled = EngineeringFlow.compiled = compiled
        try:
            sim = build_simulation(case)
        finally:
            ActuatorRotor.compiled, EngineeringFlow.compiled = old
        assert (sim.rotor._fast is not None) == compiled and bool(sim.flow._fast) == compiled
        sim.initialise()
        rows[compiled] = [sim.step() for _ in range(60)]
    for name in rows[False][0]:
        # each channel against its own magnitude over the run (a channel passing through zero has no
        # relative error of its own)
        a = np.array([r[name] for r in rows[True]], dtype=float)
        b = np.array([r[name] for r in rows[False]], dtype=float)
        close(a, b, rtol=1e-9, what=name)
