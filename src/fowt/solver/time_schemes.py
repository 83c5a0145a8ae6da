"""The time integration schemes of :class:`fowt.solver.flow.FlowSolver`, one class per scheme.

Each scheme advances the velocity by one step ``dt`` from the solver's explicit right-hand side
(``flow._rhs``: convection, diffusion, body forces, gravity, sponge) with a pressure projection
(``flow._project``) after every (sub)step:

* :class:`RK3`: the low-storage third-order Runge-Kutta scheme of Wray (1990), coefficients as in Spalart,
  Moser & Rogers (1991), J. Comput. Phys. 96, 297-324: three substeps, each projected;
* :class:`AB2`: second-order Adams-Bashforth with variable step (the first step forward Euler), the previous
  right-hand side kept on the solver (``flow.n_old``, part of its checkpoint).
"""

from __future__ import annotations

I = slice(1, -1)

RK3_GAMMA = (8.0 / 15.0, 5.0 / 12.0, 3.0 / 4.0)
RK3_ZETA = (0.0, -17.0 / 60.0, -5.0 / 12.0)


class TimeScheme:
    """One explicit step of the momentum equation with projection (see the module docstring)."""

    name = ""
    #: default sum-of-directions Courant limit and explicit diffusion-number limit of the scheme
    courant_max = 1.0
    diffusion_max = 0.25

    def step(self, flow, vel: list, t0: float, dt: float, rho_c, rho_f, mu_c) -> list:
        """The projected velocity [u, v, w] at t0 + dt from ``vel`` at t0 (``vel`` is not modified)."""
        raise NotImplementedError


class RK3(TimeScheme):
    """Wray's low-storage third-order Runge-Kutta, a projection after each of the three substeps."""

    name = "rk3"
    courant_max = 1.3
    diffusion_max = 0.6

    def step(self, flow, vel, t0, dt, rho_c, rho_f, mu_c):
        """Three substeps h_k = (gamma_k + zeta_k) dt, each projected at its end time."""
        n_prev = None
        t = t0
        for k in range(3):
            h = (RK3_GAMMA[k] + RK3_ZETA[k]) * dt
            n_new = flow._rhs(*vel, t, rho_c, rho_f, mu_c)
            new = [q.copy() for q in vel]
            for c in range(3):
                upd = RK3_GAMMA[k] * n_new[c]
                if n_prev is not None:
                    upd += RK3_ZETA[k] * n_prev[c]
                new[c][I, I, I] += dt * upd
            t = t + h
            flow._project(new, vel, t, h, rho_f)
            vel = new
            n_prev = n_new
        return vel


class AB2(TimeScheme):
    """Second-order Adams-Bashforth with variable step; forward Euler without a previous right-hand side."""

    name = "ab2"
    courant_max = 0.4
    diffusion_max = 0.25

    def step(self, flow, vel, t0, dt, rho_c, rho_f, mu_c):
        """u^{n+1} = u^n + dt ((1 + b) N^n - b N^{n-1}), b = dt / (2 dt_old); the right-hand side kept."""
        n_new = flow._rhs(*vel, t0, rho_c, rho_f, mu_c)
        new = [q.copy() for q in vel]
        if flow.n_old is None:
            coef = (1.0, 0.0)
        else:
            beta = dt / (2.0 * flow.dt_old)
            coef = (1.0 + beta, -beta)
        for c in range(3):
            upd = coef[0] * n_new[c]
            if flow.n_old is not None:
                upd += coef[1] * flow.n_old[c]
            new[c][I, I, I] += dt * upd
        flow._project(new, vel, t0 + dt, dt, rho_f)
        flow.n_old = n_new
        return new


SCHEMES = {"rk3": RK3, "ab2": AB2}


def time_scheme(name: str) -> TimeScheme:
    """The scheme called ``name`` ('rk3' or 'ab2')."""
    from fowt.errors import InputError

    if name not in SCHEMES:
        raise InputError("scheme", name, "'rk3' or 'ab2'")
    return SCHEMES[name]()
