"""Incident waves in finite depth: linear (Airy) components, regular Stokes second order, JONSWAP seas.

Earth frame (x downwind, z up, still water at z = 0, seabed at z = -d). A wave component of amplitude a,
circular frequency w, wave number k and heading beta (direction of propagation, rad from +x toward +y) has phase
theta = k (x cos beta + y sin beta) - w t + phi. All kinematics are vectorised over points, times and components.

* Dispersion w^2 = g k tanh(k d) is solved by Newton's method from the Fenton & McKee (1990) estimate, to
  machine precision (:func:`wave_number`).
* Irregular long-crested seas (:func:`irregular_components`): JONSWAP / Pierson-Moskowitz spectra cut into equal
  bins (uniform or jittered frequencies), amplitudes sqrt(2 S dw) (or Rayleigh), random phases from a seed.
* Linear potential (Dean & Dalrymple 1991, ch. 4): u = a w cosh(k(z+d))/sinh(kd) cos theta,
  w_z = a w sinh(k(z+d))/sinh(kd) sin theta, p_dyn = rho g a cosh(k(z+d))/cosh(kd) cos theta.
* Stokes second order for one regular component (Dean & Dalrymple 1991, Sec. 11.2): eta_2, the second-harmonic
  potential (3/8) a^2 w cosh(2k(z+d))/sinh^4(kd) sin(2 theta) and the second-order Bernoulli pressure.
* Above the mean level the kinematics are stretched: Wheeler (1970) z' = d (z - eta)/(d + eta) (default),
  "vertical" (z' = min(z, 0)), "extrapolation" (first-order Taylor expansion about z = 0) or "none".
  Points above the instantaneous surface get zero velocity, acceleration and dynamic pressure.
* An optional uniform return current cancels the Stokes mass transport sum a^2 w / (2 tanh kd) (a closed flume:
  zero mean mass flux); its Doppler shift of the dispersion is neglected (third order in steepness).
* A start-up ramp r(t) = (1 - cos(pi t / T_ramp)) / 2 multiplies elevation, velocity and pressure; the
  acceleration is d(r u)/dt = r du/dt + r' u.

The accelerations are the local derivatives du/dt (the convective term is of second order and neglected, as in
HydroDyn's Morison model).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fowt.errors import ConvergenceError, InputError

GRAVITY = 9.80665
RHO_WATER = 1025.0
STRETCHING = ("wheeler", "vertical", "extrapolation", "none")

#: The OC3 study's regular sea states at 320 m depth as (period s, amplitude m) -- the values of fowt issue 4
#: for the OC3-Hywind load cases 5, 6 and 7 (Jonkman 2010, NREL/TP-500-47535, and the OC3 Phase IV cases).
SEA_STATES = {"oc3_5": (9.7, 3.66), "oc3_6": (11.3, 5.49), "oc3_7": (13.6, 9.14)}


def wave_number(omega, depth: float = np.inf, g: float = GRAVITY) -> np.ndarray:
    """Wave number k (rad/m) solving w^2 = g k tanh(k d) to machine precision (Newton on x = k d from the
    Fenton & McKee 1990 estimate x0 = y / tanh(y^(3/4))^(2/3), y = w^2 d / g). ``depth = inf``: k = w^2 / g."""
    w = np.asarray(omega, dtype=float)
    if np.any(w < 0) or not np.isfinite(w).all():
        raise InputError("omega", omega, "finite circular frequencies >= 0 (rad/s)")
    if depth <= 0:
        raise InputError("depth", depth, "a water depth > 0 (m)")
    if not np.isfinite(depth):
        return w * w / g
    y = w * w * depth / g
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(y > 0, y / np.tanh(np.maximum(y, 1e-300) ** 0.75) ** (2.0 / 3.0), 0.0)
        for _ in range(30):
            t = np.tanh(x)
            f = x * t - y
            fp = t + x * (1.0 - t * t)
            dx = np.where(y > 0, f / np.where(fp > 0, fp, 1.0), 0.0)
            x = x - dx
            if np.all(np.abs(dx) <= 4.0 * np.finfo(float).eps * np.maximum(x, 1e-300)):
                break
        else:
            raise ConvergenceError(f"dispersion relation did not converge for omega={w}, depth={depth}")
    return x / depth


def jonswap_spectrum(omega, hs: float, tp: float, gamma: float | None = None) -> np.ndarray:
    """JONSWAP spectral density S(w) (m^2 s/rad), DNV-RP-C205 (2010) Sec. 3.5.5: Pierson-Moskowitz
    (5/16) Hs^2 wp^4 w^-5 exp(-5/4 (w/wp)^-4) times the normalised peak enhancement (1 - 0.287 ln gamma)
    gamma^exp(-(w - wp)^2 / (2 sigma^2 wp^2)), sigma = 0.07 / 0.09 below / above wp. ``gamma=None``: the
    DNV / IEC 61400-3 default from Tp / sqrt(Hs)."""
    w = np.asarray(omega, dtype=float)
    if gamma is None:
        r = tp / np.sqrt(hs)
        gamma = 5.0 if r <= 3.6 else (1.0 if r >= 5.0 else float(np.exp(5.75 - 1.15 * r)))
    wp = 2.0 * np.pi / tp
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        pm = np.where(w > 0, 5.0 / 16.0 * hs ** 2 * wp ** 4 / w ** 5 * np.exp(-1.25 * (w / wp) ** -4), 0.0)
    sigma = np.where(w <= wp, 0.07, 0.09)
    return (1.0 - 0.287 * np.log(gamma)) * pm * gamma ** np.exp(-0.5 * ((w - wp) / (sigma * wp)) ** 2)


SPACINGS = ("jittered", "uniform")


def default_omega_range(tp: float) -> tuple[float, float]:
    """Default frequency range of a discretised spectrum: 0.25 wp .. 5 wp (rad/s). Energy left out of a
    JONSWAP / PM spectrum: < 0.2 % of m0 above 5 wp (the w^-5 tail), none below 0.25 wp (exp(-5/4 (wp/w)^4))."""
    wp = 2.0 * np.pi / tp
    return 0.25 * wp, 5.0 * wp


def irregular_components(hs: float, tp: float, *, gamma: float | None = None, n_components: int = 200,
                         omega_range: tuple[float, float] | None = None, seed: int = 1,
                         spacing: str = "uniform", random_amplitudes: bool = False):
    """(amplitude m, omega rad/s, phase rad) of a JONSWAP spectrum cut into ``n_components`` equal bins of
    width dw over ``omega_range`` (default :func:`default_omega_range`).

    * ``spacing="uniform"``: each component at its bin centre; the sea then repeats after 2 pi / dw
      (:func:`repeat_period`; the same wave groups, every phase moved by one common angle), which must exceed
      the record (HydroDyn's rule, WaveDOmega = 2 pi / WaveTMax).
    * ``spacing="jittered"``: each component at a uniformly random frequency inside its bin (same ``seed``),
      so the frequencies are incommensurate and the sea does not repeat: after 2 pi / dw the components'
      phases have drifted apart by uniformly random amounts in (-pi, pi) (random-frequency discretisation,
      e.g. Jefferys 1987, "Simulation of wave power spectra", Appl. Ocean Res. 9).
    * amplitudes sqrt(2 S(w_i) dw) (deterministic, HydroDyn's default), or with ``random_amplitudes`` that
      times sqrt(-ln U), U uniform in (0, 1]: Rayleigh amplitudes with the same mean energy, i.e. normally
      distributed Fourier coefficients (HydroDyn's WaveNDAmp; Tucker et al. 1984).

    The random numbers come from one ``numpy.random.default_rng(seed)`` stream in a fixed order -- phases,
    then the jitter, then the amplitude factors -- so a seed's phases are the same whatever the options."""
    if not (hs > 0 and tp > 0 and np.isfinite(hs) and np.isfinite(tp)):
        raise InputError("hs/tp", (hs, tp), "Hs > 0 (m) and Tp > 0 (s)")
    if spacing not in SPACINGS:
        raise InputError("spacing", spacing, f"one of {SPACINGS}")
    n = int(n_components)
    if n < 1 or n != n_components:
        raise InputError("n_components", n_components, "an integer >= 1")
    lo, hi = omega_range if omega_range is not None else default_omega_range(tp)
    if not (0 < lo < hi and np.isfinite(hi)):
        raise InputError("omega_range", (lo, hi), "0 < omega_min < omega_max (rad/s)")
    dw = (hi - lo) / n
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0.0, 2.0 * np.pi, n)
    jitter = rng.uniform(-0.5, 0.5, n) if spacing == "jittered" else np.zeros(n)
    w = lo + dw * (np.arange(n) + 0.5 + jitter)
    amp = np.sqrt(2.0 * jonswap_spectrum(w, hs, tp, gamma) * dw)
    if random_amplitudes:
        amp = amp * np.sqrt(-np.log1p(-rng.uniform(0.0, 1.0, n)))   # 1 - U in (0, 1]
    return amp, w, phase


def repeat_period(omega_range: tuple[float, float], n_components: int, spacing: str) -> float:
    """Time (s) after which the discretised sea repeats: 2 pi / dw for uniform spacing, inf for jittered."""
    if spacing == "jittered":
        return float("inf")
    lo, hi = omega_range
    return 2.0 * np.pi * n_components / (hi - lo)


@dataclass(frozen=True)
class WaveKinematics:
    """Incident-wave fields at points: elevation at the points' (x, y) (m), velocity and local acceleration
    (..., 3) (m/s, m/s^2), dynamic pressure (Pa, excluding the hydrostatic -rho g z), and whether the point
    is wet (below the instantaneous surface)."""

    elevation: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    pressure: np.ndarray
    wet: np.ndarray


def _ratios(k, z, d):
    """cosh(k(z+d))/sinh(kd), sinh(k(z+d))/sinh(kd), cosh(k(z+d))/cosh(kd) without overflow (z <= 0)."""
    if not np.isfinite(d):
        e = np.exp(k * z)
        return e, e, e
    e1 = np.exp(k * z)
    e2 = np.exp(-k * (z + 2.0 * d))
    e3 = np.exp(-2.0 * k * d)
    return (e1 + e2) / (1.0 - e3), (e1 - e2) / (1.0 - e3), (e1 + e2) / (1.0 + e3)


class Waves:
    """Incident wave field: a sum of linear components, optionally Stokes second order (single component).

    Use the constructors :meth:`still`, :meth:`airy`, :meth:`stokes2`, :meth:`jonswap` and :func:`sea_state`.
    The object is immutable; ``elevation`` and ``kinematics`` are pure functions of position and time.
    """

    def __init__(self, amplitude, omega, heading=0.0, phase=0.0, *, depth: float = 320.0, order: int = 1,
                 stretching: str = "wheeler", ramp_time: float = 0.0, return_current: bool = False,
                 g: float = GRAVITY, rho: float = RHO_WATER):
        a = np.atleast_1d(np.asarray(amplitude, dtype=float))
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        try:
            a, w, beta, phi = np.broadcast_arrays(a, w, np.asarray(heading, dtype=float), np.asarray(phase, float))
        except ValueError:
            raise InputError("amplitude/omega/heading/phase", (np.shape(amplitude), np.shape(omega),
                                                              np.shape(heading), np.shape(phase)),
                             "arrays of one common length (one entry per component)") from None
        if (a < 0).any() or not np.isfinite(a).all():
            raise InputError("amplitude", amplitude, "finite amplitudes >= 0 (m)")
        if (w <= 0).any() or not np.isfinite(w).all():
            raise InputError("omega", omega, "finite circular frequencies > 0 (rad/s)")
        if not (depth > 0):
            raise InputError("depth", depth, "a water depth > 0 (m)")
        if order not in (1, 2):
            raise InputError("order", order, "1 (Airy) or 2 (Stokes second order)")
        if order == 2 and a.size != 1:
            raise InputError("order", order, "second order only for one regular component")
        if stretching not in STRETCHING:
            raise InputError("stretching", stretching, f"one of {STRETCHING}")
        if not ramp_time >= 0:
            raise InputError("ramp_time", ramp_time, ">= 0 (s)")
        self.amplitude = a.copy()
        self.omega = w.copy()
        self.heading = beta.copy()
        self.phase = phi.copy()
        self.depth = float(depth)
        self.order = int(order)
        self.stretching = stretching
        self.ramp_time = float(ramp_time)
        self.g = float(g)
        self.rho = float(rho)
        self.k = wave_number(self.omega, self.depth, self.g)
        self._cb, self._sb = np.cos(self.heading), np.sin(self.heading)
        kd = self.k * self.depth
        if order == 2 and np.isfinite(self.depth) and kd[0] < 0.3:
            # Ursell number too large: Stokes theory is invalid in very shallow water
            raise InputError("order", order, f"kd >= 0.3 for Stokes second order (kd = {kd[0]:.3f})")
        if return_current:
            if not np.isfinite(self.depth):
                raise InputError("return_current", True, "a finite depth")
            # each component's Stokes transport a^2 w / (2 tanh kd) along its heading, returned over the depth
            q = a * a * w / (2.0 * np.tanh(kd))
            self.current_vector = -np.array([np.sum(q * self._cb), np.sum(q * self._sb)]) / self.depth
        else:
            self.current_vector = np.zeros(2)
        self.current = float(np.hypot(*self.current_vector))
        self.return_current = bool(return_current)

    # -- constructors ----------------------------------------------------------------------------------------
    @classmethod
    def still(cls, depth: float = 320.0, **kw) -> "Waves":
        """Still water (one component of zero amplitude)."""
        return cls(0.0, 1.0, depth=depth, **kw)

    @classmethod
    def airy(cls, amplitude: float, period: float, *, heading: float = 0.0, phase: float = 0.0, **kw) -> "Waves":
        """Regular linear wave of amplitude (m) and period (s)."""
        if not period > 0:
            raise InputError("period", period, "> 0 (s)")
        return cls(amplitude, 2.0 * np.pi / period, heading, phase, order=1, **kw)

    @classmethod
    def stokes2(cls, amplitude: float, period: float, *, heading: float = 0.0, phase: float = 0.0,
                **kw) -> "Waves":
        """Regular Stokes second-order wave; ``amplitude`` is the first-order amplitude a = H / 2."""
        if not period > 0:
            raise InputError("period", period, "> 0 (s)")
        return cls(amplitude, 2.0 * np.pi / period, heading, phase, order=2, **kw)

    @classmethod
    def jonswap(cls, hs: float, tp: float, *, gamma: float | None = None, heading: float = 0.0,
                n_components: int = 200, omega_range: tuple[float, float] | None = None, seed: int = 1,
                spacing: str = "uniform", random_amplitudes: bool = False, **kw) -> "Waves":
        """Irregular long-crested sea from a JONSWAP spectrum (``gamma=1``: Pierson-Moskowitz), see
        :func:`irregular_components` for the discretisation (``n_components`` bins over ``omega_range``,
        default 0.25 wp .. 5 wp; ``spacing`` 'uniform' (mid-bin) or 'jittered'; random phases from ``seed``)."""
        amp, w, phase = irregular_components(hs, tp, gamma=gamma, n_components=n_components,
                                             omega_range=omega_range, seed=seed, spacing=spacing,
                                             random_amplitudes=random_amplitudes)
        return cls(amp, w, heading, phase, order=1, **kw)

    @classmethod
    def pierson_moskowitz(cls, hs: float, tp: float, **kw) -> "Waves":
        """Irregular long-crested sea from the Pierson-Moskowitz spectrum (JONSWAP with gamma = 1)."""
        return cls.jonswap(hs, tp, gamma=1.0, **kw)

    # -- fields ------------------------------------------------------------------------------------------------
    def ramp(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Ramp factor and its time derivative at times t."""
        t = np.asarray(t, dtype=float)
        if self.ramp_time <= 0:
            return np.ones_like(t), np.zeros_like(t)
        s = np.clip(t / self.ramp_time, 0.0, 1.0)
        r = 0.5 * (1.0 - np.cos(np.pi * s))
        dr = np.where((t > 0) & (t < self.ramp_time), 0.5 * np.pi / self.ramp_time * np.sin(np.pi * s), 0.0)
        return r, dr

    def _theta(self, x, y, t):
        return (self.k * (x[..., None] * self._cb + y[..., None] * self._sb) - self.omega * t[..., None]
                + self.phase)

    def _eta_unramped(self, theta):
        eta = (self.amplitude * np.cos(theta)).sum(-1)
        if self.order == 2:
            eta = eta + self._eta2_coef() * np.cos(2.0 * theta[..., 0])
        return eta

    def _eta2_coef(self) -> float:
        a, k, d = self.amplitude[0], self.k[0], self.depth
        if not np.isfinite(d):
            return 0.5 * k * a * a
        kd = k * d
        return k * a * a / 4.0 * np.cosh(kd) * (2.0 + np.cosh(2 * kd)) / np.sinh(kd) ** 3

    def elevation(self, x, y, t) -> np.ndarray:
        """Free-surface elevation (m) at horizontal positions (x, y) and times t (broadcast together)."""
        x, y, t = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float), np.asarray(t, float))
        r, _ = self.ramp(t)
        return r * self._eta_unramped(self._theta(x, y, t))

    def kinematics(self, points, t) -> WaveKinematics:
        """Elevation, velocity, local acceleration and dynamic pressure at ``points`` (..., 3) and times ``t``
        (scalar or broadcastable to points[..., 0])."""
        p = np.asarray(points, dtype=float)
        if p.shape[-1] != 3:
            raise InputError("points", f"shape {p.shape}", "(..., 3) coordinates")
        x, y, z = p[..., 0], p[..., 1], p[..., 2]
        t = np.broadcast_to(np.asarray(t, dtype=float), x.shape)
        theta = self._theta(x, y, t)
        eta0 = self._eta_unramped(theta)
        r, dr = self.ramp(t)
        eta = r * eta0
        d = self.depth
        wet = z <= eta
        # evaluation elevation
        if self.stretching == "wheeler" and np.isfinite(d):
            ze = d * (z - eta) / (d + eta)
        elif self.stretching == "none":
            ze = z
        else:
            ze = np.minimum(z, 0.0)
        ze = np.minimum(ze, 0.0) if self.stretching != "none" else ze
        a, w, k = self.amplitude, self.omega, self.k
        c_s, s_s, c_c = _ratios(k, ze[..., None], d)
        cth, sth = np.cos(theta), np.sin(theta)
        # horizontal speed of each component along its heading, and its local time derivative
        hc = a * w * c_s * cth
        dhc = a * w * w * c_s * sth
        uz = (a * w * s_s * sth).sum(-1)
        duz = (-a * w * w * s_s * cth).sum(-1)
        pd = self.rho * self.g * (a * c_c * cth).sum(-1)
        if self.stretching == "extrapolation":
            above = np.maximum(z, 0.0)
            # first-order Taylor expansion about z = 0: d/dz of the horizontal ratio is k times the vertical one
            c0, s0, _ = _ratios(k, np.zeros_like(ze)[..., None], d)
            hc = hc + above[..., None] * (a * w * k * s0 * cth)
            dhc = dhc + above[..., None] * (a * w * w * k * s0 * sth)
            uz = uz + above * (a * w * k * c0 * sth).sum(-1)
            duz = duz + above * (-a * w * w * k * c0 * cth).sum(-1)
            tk = np.tanh(k * d) if np.isfinite(d) else np.ones_like(k)
            pd = pd + above * self.rho * self.g * (a * k * tk * cth).sum(-1)
        if self.order == 2:
            a1, w1, k1 = a[0], w[0], k[0]
            th2 = 2.0 * theta[..., 0]
            if np.isfinite(d):
                s4 = np.sinh(k1 * d) ** 4
                ch2 = np.cosh(2.0 * k1 * (ze + d))
                sh2 = np.sinh(2.0 * k1 * (ze + d))
                s2 = np.sinh(k1 * d) ** 2
                c2 = 0.75 * a1 * a1 * w1 * k1 / s4
                hc = hc.copy()
                dhc = dhc.copy()
                hc[..., 0] += c2 * ch2 * np.cos(th2)
                dhc[..., 0] += 2.0 * w1 * c2 * ch2 * np.sin(th2)
                uz = uz + c2 * sh2 * np.sin(th2)
                duz = duz - 2.0 * w1 * c2 * sh2 * np.cos(th2)
                q = 0.25 * (a1 * w1) ** 2 / s2
                pd = pd + self.rho * (0.75 * a1 * a1 * w1 * w1 * ch2 / s4 * np.cos(th2)
                                      - q * (ch2 + np.cos(th2)) + q)
            else:
                # deep water: the second-order potential vanishes; the second-order pressure is -rho |u1|^2 / 2
                pd = pd - 0.5 * self.rho * (a1 * w1) ** 2 * np.exp(2.0 * k1 * ze)
        vel = np.empty(x.shape + (3,))
        acc = np.empty(x.shape + (3,))
        ux, uy = (hc * self._cb).sum(-1), (hc * self._sb).sum(-1)
        ax, ay = (dhc * self._cb).sum(-1), (dhc * self._sb).sum(-1)
        # ramp: r u, d(r u)/dt = r du/dt + r' u
        vel[..., 0], vel[..., 1] = r * ux, r * uy
        acc[..., 0], acc[..., 1] = r * ax + dr * ux, r * ay + dr * uy
        vel[..., 2] = r * uz
        acc[..., 2] = r * duz + dr * uz
        if self.return_current:
            vel[..., 0] += self.current_vector[0]
            vel[..., 1] += self.current_vector[1]
        pd = r * pd
        vel[~wet] = 0.0
        acc[~wet] = 0.0
        pd = np.where(wet, pd, 0.0)
        return WaveKinematics(elevation=eta, velocity=vel, acceleration=acc, pressure=pd, wet=wet)


def sea_state(name: str, *, order: int = 1, depth: float = 320.0, heading: float = 0.0, **kw) -> Waves:
    """A named regular sea state of :data:`SEA_STATES` (OC3, 320 m depth) as Airy (order 1) or Stokes
    second-order (order 2) waves."""
    try:
        period, amplitude = SEA_STATES[name]
    except KeyError:
        raise InputError("sea_state", name, f"one of {sorted(SEA_STATES)}") from None
    ctor = Waves.airy if order == 1 else Waves.stokes2
    return ctor(amplitude, period, heading=heading, depth=depth, **kw)
