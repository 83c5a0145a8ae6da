"""Free decay of the floating system in still water without wind (the library behind ``fowt decay``).

The whole OC3-Hywind system (platform + tower + rotor-nacelle assembly from ``fowt.cases.presets``) is one rigid
body (:mod:`fowt.struct.rigid`) loaded by gravity, hydrostatics (:mod:`fowt.hydro.hydrostatics`; linear as in
HydroDyn by default, or nonlinear on the instantaneous wetted mesh), Morison drag and added mass
(:mod:`fowt.hydro.morison`), the platform's additional damping and yaw spring, and the quasi-static mooring
(:mod:`fowt.mooring`). It starts from the static equilibrium displaced in one DoF; the natural period comes
from the mean spacing of up-crossings through the equilibrium and the damping ratio from the logarithmic
decrement of successive peaks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
#: default initial offsets from equilibrium (m for translations, deg for rotations) and run lengths (s)
DEFAULT_OFFSET = {"surge": 10.0, "sway": 10.0, "heave": 2.0, "roll": 3.0, "pitch": 3.0, "yaw": 5.0}
DEFAULT_DURATION = {"surge": 600.0, "sway": 600.0, "heave": 200.0, "roll": 200.0, "pitch": 200.0, "yaw": 60.0}


class FloatingSystem:
    """Rigid floating turbine with its hydrostatic, hydrodynamic, mooring and additional loads (still water)."""

    def __init__(self, platform, turbine, *, hydrostatics: str = "linear", waves=None, n_theta: int = 64):
        from fowt.cases.platform import rigid_components
        from fowt.hydro.hydrostatics import Hull, hydrostatics as hs_fn
        from fowt.hydro.members import strip_model
        from fowt.mooring import MooringSystem
        from fowt.struct.rigid import RigidBody6DOF, combine_mass

        if hydrostatics not in ("linear", "nonlinear"):
            from fowt.errors import InputError
            raise InputError("hydrostatics", hydrostatics, "'linear' or 'nonlinear'")
        self.platform = platform
        self.components = rigid_components(turbine, platform)
        self.mass_properties = combine_mass(self.components)
        self.body = RigidBody6DOF(self.mass_properties, g=platform.g)
        self.hull = Hull.from_platform(platform, n_theta)
        self.hs = hs_fn(self.hull, platform.rho, platform.g)
        self.hydrostatics = hydrostatics
        self.morison = strip_model(platform, waves)
        self.mooring = MooringSystem.from_definition(platform.mooring) if platform.mooring is not None else None

    def static_load(self, pose) -> np.ndarray:
        from fowt.hydro.hydrostatics import hydrostatic_load, linear_hydrostatic_load
        from fowt.hydro.morison import additional_load

        q = np.asarray(pose, dtype=float)
        if self.hydrostatics == "linear":
            f = linear_hydrostatic_load(self.hs, q)
        else:
            f = hydrostatic_load(self.hull, q, self.platform.rho, self.platform.g)
        f = f + self.body.gravity_load(q) + additional_load(self.platform, q, np.zeros(6))
        if self.mooring is not None:
            f = f + self.mooring.force(q)
        return f

    def load(self, t, pose, velocity) -> np.ndarray:
        """Total load 6-vector: static loads + additional damping + Morison (added mass excluded)."""
        f = self.static_load(pose) - self.platform.additional_damping @ velocity
        return f + self.morison.loads(pose, velocity, t, with_added_mass=False).force

    def equilibrium(self, force_tol: float = 1.0, moment_tol: float = 100.0, max_iter: int = 30) -> np.ndarray:
        """Static equilibrium pose: Newton on the static load with a central-difference Jacobian, until the
        residual force is below ``force_tol`` (N) and the moment below ``moment_tol`` (N m) -- the noise floor of
        the mooring solve (end point within 1e-9 L) is about 1e-2 N and a few N m."""
        from fowt.coupling.platform_slot import static_equilibrium
        from fowt.errors import ConvergenceError

        steps = np.array([1e-3, 1e-3, 1e-3, 1e-5, 1e-5, 1e-5])
        q, f, ok = static_equilibrium(self.static_load, np.zeros(6), steps, lambda f: np.abs(f[:3]).max() < force_tol
                                      and np.abs(f[3:]).max() < moment_tol, max_iter)
        if ok:
            return q
        raise ConvergenceError(f"static equilibrium not found in {max_iter} Newton steps (residual {f}, pose {q})")


    def linear_modes(self, pose=None) -> tuple[np.ndarray, np.ndarray, list[str]]:
        """Linearised natural frequencies (Hz) about ``pose`` (default: the static equilibrium): generalised
        eigenproblem K phi = w^2 M phi with M = rigid-body mass + Morison added mass about the reference point
        and K = -d(static load)/dq by central differences (hydrostatic + gravity + mooring + additional).
        Returns (frequencies ascending, mode shapes as columns, dominant DoF of each mode by kinetic energy)."""
        import scipy.linalg as sl

        q = self.equilibrium() if pose is None else np.asarray(pose, dtype=float)
        M = self.body.mass_matrix + self.morison.added_mass(q)
        K = np.empty((6, 6))
        steps = [1e-3] * 3 + [1e-5] * 3
        for j in range(6):
            dq = np.zeros(6)
            dq[j] = steps[j]
            K[:, j] = -(self.static_load(q + dq) - self.static_load(q - dq)) / (2 * steps[j])
        w2, V = sl.eig(K, M)
        f = np.sqrt(np.abs(w2.real)) / (2 * np.pi)
        order = np.argsort(f)
        f, V = f[order], V[:, order].real
        energy = V * (M @ V)
        names = [DOFS[int(np.argmax(energy[:, i]))] for i in range(6)]
        return f, V, names


@dataclass(frozen=True)
class DecayResult:
    dof: str
    time: np.ndarray
    pose: np.ndarray
    equilibrium: np.ndarray
    period_s: float
    damping_ratio: float

    @property
    def column(self) -> int:
        """The column of :attr:`pose` that decays (the order of :data:`DOFS`)."""
        return DOFS.index(self.dof)


def decay_metrics(t: np.ndarray, x: np.ndarray, x_eq: float) -> tuple[float, float]:
    """Natural period from the mean spacing of up-crossings of x through x_eq (linear interpolation) and
    damping ratio from the logarithmic decrement delta of successive positive peaks,
    zeta = delta / sqrt(4 pi^2 + delta^2)."""
    y = x - x_eq
    i = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    tc = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    period = float(np.mean(np.diff(tc))) if tc.size >= 2 else float("nan")
    peaks = []
    for a, b in zip(tc[:-1], tc[1:]):
        seg = (t >= a) & (t < b)
        if seg.any():
            peaks.append(y[seg].max())
    peaks = np.array([p for p in peaks if p > 0])
    if peaks.size >= 2:
        delta = float(np.mean(np.log(peaks[:-1] / peaks[1:])))
        zeta = delta / np.sqrt(4 * np.pi ** 2 + delta ** 2)
    else:
        zeta = float("nan")
    return period, float(zeta)


#: largest roll/pitch start (deg): the linear hydrostatics and the Morison strips are small-angle models (the
#: case schema bounds initial roll and pitch the same way)
MAX_TILT_DEG = 30.0


def _check_start(system: FloatingSystem, dof: str, q0: np.ndarray, offset) -> None:
    """InputError for a start outside the model: the waterline off the hull in heave (above the keel, below the
    hull top), a tilt beyond MAX_TILT_DEG, a yaw beyond 180 deg."""
    from fowt.errors import InputError

    p = system.platform
    z = p.hull_z if not p.members else np.array([-p.draft, max(max(m.a[2], m.b[2]) for m in p.members)])
    if dof == "heave" and not (-z[-1] < q0[2] < -z[0]):
        raise InputError("offset", offset, f"a heave start that keeps the waterline on the hull: equilibrium + "
                         f"offset within ({-z[-1]:g}, {-z[0]:g}) m (hull top {z[-1]:g} m, draft {-z[0]:g} m)")
    if dof in ("roll", "pitch") and abs(np.rad2deg(q0[DOFS.index(dof)])) > MAX_TILT_DEG:
        raise InputError("offset", offset, f"a {dof} start within +-{MAX_TILT_DEG:g} deg of upright (small-angle "
                         "hydrostatics and Morison strips)")
    if dof == "yaw" and abs(np.rad2deg(q0[5])) > 180.0:
        raise InputError("offset", offset, "a yaw start within +-180 deg")


def free_decay(system: FloatingSystem, dof: str, *, offset: float | None = None, duration: float | None = None,
               dt: float = 0.05, progress: bool = False) -> DecayResult:
    """Free decay in still water from equilibrium + ``offset`` (m or deg) in ``dof``."""
    from fowt.errors import InputError

    if dof not in DOFS:
        raise InputError("dof", dof, f"one of {DOFS}")
    j = DOFS.index(dof)
    off = DEFAULT_OFFSET[dof] if offset is None else float(offset)
    if j >= 3:
        off = np.deg2rad(off)
    T = DEFAULT_DURATION[dof] if duration is None else float(duration)
    if not (T > 0 and dt > 0 and T >= 10 * dt):
        raise InputError("duration/dt", (T, dt), "duration > 0 and a time step dt > 0 at least 10 times smaller")
    q_eq = system.equilibrium()
    q0 = q_eq.copy()
    q0[j] += off
    _check_start(system, dof, q0, offset if offset is not None else DEFAULT_OFFSET[dof])
    body = system.body
    body.x[:] = 0.0
    body.x[:6] = q0
    body.time = 0.0
    n = int(round(T / dt))
    ts = np.empty(n + 1)
    poses = np.empty((n + 1, 6))
    ts[0], poses[0] = 0.0, body.pose
    it = range(n)
    if progress:
        from tqdm import tqdm
        it = tqdm(it, desc=f"decay {dof}", unit="step")
    for k in it:
        A = system.morison.added_mass(body.pose, body.time)
        body.advance(dt, system.load, added_mass=A)
        ts[k + 1], poses[k + 1] = body.time, body.pose
    period, zeta = decay_metrics(ts, poses[:, j], q_eq[j])
    if not np.isfinite(period):
        raise InputError("duration", T, f"a run long enough for two {dof} cycles through equilibrium "
                                        "(increase --duration)")
    return DecayResult(dof=dof, time=ts, pose=poses, equilibrium=q_eq, period_s=period, damping_ratio=zeta)


__all__ = ["DOFS", "DEFAULT_OFFSET", "DEFAULT_DURATION", "FloatingSystem", "DecayResult", "decay_metrics",
           "free_decay"]
