"""The anisotropic actuator-line kernel of the LES rotor, and the filtered lifting-line correction's fixed point."""

import numpy as np
import pytest

from fowt.alm import TipLoss
from fowt.alm.grids import CartesianGrid
from fowt.alm.projection import grid_interaction, line_kernel, spread


def _grid(h=0.5, L=24.0):
    f = np.arange(0.0, L + 1e-9, h)
    return CartesianGrid(f, f, f)


def test_line_kernel_moments_match_its_widths():
    """Resolved on a fine grid, the spread force integrates to the point force, has its centroid at the point
    and the variances eps_a^2 / 2 along the axis and eps^2 / 2 across it (exp(-d^2/e^2) has variance e^2/2)."""
    g = _grid()
    p = np.array([[12.1, 11.8, 12.3]])
    ax = np.array([[0.0, 0.6, 0.8]])
    eps, ea = 2.5, 1.0
    inter = grid_interaction(g, p, eps, 3.5, axis=ax, eps_axis=np.array([ea]))
    f = np.array([[0.0, 0.0, 1000.0]])
    dens = spread(inter, f)                                   # (n_cells, 3) N/m^3, not renormalised
    xc = np.stack(np.meshgrid(*g.centres_1d, indexing="ij"), -1).reshape(-1, 3)
    vol = np.prod(np.meshgrid(*g.widths_1d, indexing="ij"), axis=0).reshape(-1)
    m = dens[:, 2] * vol
    assert m.sum() == pytest.approx(1000.0, rel=2e-3)
    d = xc - p[0]
    assert np.allclose((m[:, None] * d).sum(0) / m.sum(), 0.0, atol=1e-3)
    par = d @ ax[0]
    perp2 = (d * d).sum(1) - par ** 2
    assert (m * par ** 2).sum() / m.sum() == pytest.approx(ea ** 2 / 2, rel=0.01)
    assert (m * perp2).sum() / m.sum() / 2 == pytest.approx(eps ** 2 / 2, rel=0.01)


def test_line_kernel_with_equal_widths_is_the_isotropic_gaussian():
    g = _grid(1.0)
    p = np.array([[10.3, 12.2, 11.7], [8.0, 9.5, 14.1]])
    iso = grid_interaction(g, p, 3.0, 3.0)
    lin = grid_interaction(g, p, 3.0, 3.0, axis=np.array([[1.0, 2.0, 2.0], [0.0, 0.0, 1.0]]),
                           eps_axis=np.array([3.0, 3.0]))
    a = spread(iso, np.ones((2, 3)))
    b = spread(lin, np.ones((2, 3)))
    assert np.allclose(a, b, rtol=1e-12, atol=1e-15)
    assert line_kernel(0.0, 0.0, 3.0, 3.0) == pytest.approx(1.0 / (27.0 * np.pi ** 1.5))


def test_fllc_converges_to_the_correction_of_its_own_corrected_circulation():
    """On a frozen inflow the pipeline's relaxed correction converges to du = F(G(u0 + du)): the correction of
    the circulation the corrected forces carry (Martinez-Tossas & Meneveau 2019), not of the uncorrected one."""
    from fowt.alm.line import ActuatorLine, RotorState
    from fowt.alm.pipeline import FilteredLiftingLineCorrection, ForcePipeline
    from fowt.cases.presets import nrel5mw

    t = nrel5mw()
    line = ActuatorLine(t, 30, nacelle=False, tower=False, tip_loss=TipLoss.NONE, hub_loss=False)
    st = RotorState(azimuth=0.3, rotor_speed=12.1 * np.pi / 30, pitch=0.0)
    kin = line.kinematics(st)
    u0 = np.zeros((line.n_points, 3))
    u0[:, 0] = 11.4 * 0.75

    class Frozen:
        def sample(self, p):
            return u0

        def spread(self, *a):
            pass

    eps = 15.0
    corr = FilteredLiftingLineCorrection()
    pipe = ForcePipeline(line, eps, corrections=[corr])
    for _ in range(80):
        res = pipe.step(st, Frozen(), wind_speed=11.4)
    du = res.u - u0
    fresh = FilteredLiftingLineCorrection(relaxation=1.0)
    target = fresh(line, kin, res.u, res.loads, np.full(line.n_points, eps))    # G of the corrected loads
    naive = fresh.__class__(relaxation=1.0)(line, kin, u0, line.forces(kin, u0, wind_speed=11.4),
                                            np.full(line.n_points, eps))       # G of the uncorrected loads
    scale = np.abs(target).max()
    assert np.abs(du - target).max() < 1e-6 * scale
    assert np.abs(naive - target).max() > 0.02 * scale     # the difference the fix makes is not negligible


@pytest.mark.parametrize("span_eps", [0.5, None])
def test_coupled_les_puts_the_rotor_thrust_at_the_radii_of_the_blade_loads(span_eps):
    """Why the near wake of the coupled LES has a hub jet since issue 17 (the root cause of the centreline
    deficits the post-processing end-to-end tests measured at 1 D): the rotor's NREL 5-MW blades carry no lift
    inside r ~ 11 m (the root cylinders; BEM axial induction 0.03-0.05 there, 0.24-0.31 outboard), and the
    line kernel (eps = 2 dx across the blade, dx / 2 along it) puts the thrust at the radii the blade points
    carry it, while the isotropic kernel of eps = 2 dx (0.5 R at R/4) spreads the inner blade points' thrust
    over the hub (the disc inside 0.2 R is 4 % of its area). Through ``LESFlow.spread`` with the loop's observation (the blade axes of the kinematics), a
    rotor of 24 azimuths at R/4: the fraction of the spread thrust inside r < 0.2 R is the blades' own (1.25 %,
    within 0.5 % of the rotor thrust) with the line kernel; the isotropic kernel moves over 3x that there."""
    from types import SimpleNamespace

    from fowt.alm.line import ActuatorLine, RotorState
    from fowt.cases.presets import nrel5mw
    from fowt.coupling.les import LESSettings, build_les_flow
    from fowt.solver.flow import I

    t = nrel5mw()
    R = t.geometry.tip_radius
    line = ActuatorLine(t, 30, nacelle=False, tower=False, tip_loss=TipLoss.NONE, hub_loss=False)
    kin0 = line.kinematics(RotorState(azimuth=0.0, rotor_speed=1.267, pitch=0.0))
    hub = kin0.apex
    st = LESSettings(cells_per_radius=4, span_eps=span_eps, fllc=False)
    flow = build_les_flow(t, wind_speed=11.4, settings=st, domain=(2 * R, 3 * R, 3 * R), x0=hub[0] - R,
                          hub=tuple(hub), uniform=True)
    g = flow.mesh
    xc = np.stack(np.meshgrid(*g.centres_1d, indexing="ij"), -1)
    vol = np.prod(np.meshgrid(*g.widths_1d, indexing="ij"), axis=0)
    d = xc - hub
    r_cell = np.linalg.norm(d - (d @ kin0.shaft)[..., None] * kin0.shaft, axis=-1)
    spread_in = spread_all = blade_in = blade_all = 0.0
    u = np.zeros((line.n_points, 3))
    u[:, 0] = 0.75 * 11.4
    for psi in np.linspace(0.0, 2 * np.pi / 3, 8, endpoint=False):       # 24 blade azimuths
        kin = line.kinematics(RotorState(azimuth=psi, rotor_speed=1.267, pitch=0.0))
        f = line.forces(kin, u).force
        flow.observe(SimpleNamespace(kinematics=kin, blade_points=kin.velocity_positions[line.blade]))
        flow.spread(kin.positions, -f, 0.0)
        thrust = -(np.moveaxis(flow.solver.force[:, I, I, I], 0, -1) @ kin.shaft) * vol   # N per cell
        spread_in += thrust[r_cell < 0.2 * R].sum()
        spread_all += thrust.sum()
        rb = np.linalg.norm((kin.positions - hub) - np.outer((kin.positions - hub) @ kin.shaft, kin.shaft), axis=1)
        fb = f @ kin.shaft
        blade_in += fb[rb < 0.2 * R].sum()
        blade_all += fb.sum()
    assert spread_all == pytest.approx(blade_all, rel=1e-9)                # the kernel re-normalised per point
    share_blades, share_spread = blade_in / blade_all, spread_in / spread_all
    assert share_blades < 0.05                                               # the root cylinders and first airfoils
    if span_eps is not None:
        assert share_spread == pytest.approx(share_blades, abs=0.005)     # measured 1.5 % against 1.25 %
    else:
        assert share_spread > 3.0 * share_blades                          # measured 5.5 %
