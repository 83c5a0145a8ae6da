"""What the physics allows: a case is checked against physical limits before it runs, each refusal naming the
key, its value and the limit crossed.

* wind speed: at most :data:`MAX_WIND_SPEED`, the IEC 61400-1 (ed. 4, 2019, sec. 6.3.2.1) class I extreme
  3-s gust with a 50-year recurrence, 1.4 V_ref with V_ref = 50 m/s; faster wind is outside every turbine's
  design envelope (and outside what the aerodynamic and mooring models are meant for).
* water depth: deeper than the platform's draft (the keel cannot sit below the sea bed).
* wave steepness: below the breaking limit H / L = tanh(k d) / 7 (Miche 1944; 1/7 in deep water, Michell
  1893), with the first-order height H = 2 a and the finite-depth wavelength L = 2 pi / k from
  w^2 = g k tanh(k d).
* coupling time step: the explicit coupling carries the blade modes through loads lagged by one step, whose
  stability limit is that of central differences, omega dt <= 2 (Hughes 1987, *The Finite Element Method*,
  sec. 9.1.3), at the highest blade mode the loop resolves (:data:`COUPLED_BLADE_MODES`); with controllers on
  the generator-speed filter's corner frequency must lie below the Nyquist frequency pi / dt of the sampling.

Wind below the turbine's cut-in (down to 0 m/s) is allowed: the rotor idles or is parked, and the power,
thrust and tip-speed coefficients, undefined without inflow, are written as NaN (see
:data:`fowt.coupling.output.NO_INFLOW_MPS`).
"""

from __future__ import annotations

import numpy as np

from fowt.errors import InputError

#: upper bound of the mean wind speed, m/s: IEC 61400-1 class I extreme 3-s gust, 1.4 x 50 m/s
MAX_WIND_SPEED = 70.0
#: blade modes (flap 1, edge 1, flap 2) the coupled loop resolves; higher beam modes are left to the
#: unconditionally stable Newmark integration of the blades
COUPLED_BLADE_MODES = 3


def breaking_amplitude(period: float, depth: float) -> tuple[float, float, float]:
    """(largest first-order amplitude before breaking, wavelength L, limiting steepness H/L) for a regular
    wave of ``period`` (s) in water of ``depth`` (m): H_max / L = tanh(k d) / 7 (Miche 1944)."""
    from fowt.hydro.waves import wave_number

    k = float(wave_number(2.0 * np.pi / period, depth))
    wavelength = 2.0 * np.pi / k
    steepness = np.tanh(k * depth) / 7.0
    return 0.5 * steepness * wavelength, wavelength, steepness


def check_case_limits(case, turbine, platform=None) -> None:
    """Raise :class:`InputError` for the first physical limit ``case`` crosses (see the module docstring).

    turbine: the case's :class:`fowt.cases.turbine.Turbine`; platform: its
    :class:`fowt.cases.platform.Platform` (None: fixed-bottom or no platform).
    """
    file = case.file
    u = float(case.wind.speed)
    if u > MAX_WIND_SPEED:
        raise InputError("wind.speed_mps", u, f"<= {MAX_WIND_SPEED:g} m/s, the IEC 61400-1 class I extreme 3-s "
                         "gust (1.4 x V_ref, V_ref = 50 m/s); faster wind is beyond any turbine's design "
                         "envelope", file=file)
    w = case.waves
    if platform is not None and w.depth <= platform.draft:
        raise InputError("waves.depth_m", float(w.depth), f"> {platform.draft:g} m, the draft of the "
                         f"{case.platform.name} platform (its keel would be below the sea bed)", file=file)
    if w.kind != "none" and w.amplitude > 0.0:
        a_max, wavelength, steepness = breaking_amplitude(w.period, w.depth)
        if w.amplitude > a_max:
            raise InputError("waves.amplitude_m", float(w.amplitude),
                             f"<= {a_max:.4g} m: H = 2a = {2 * w.amplitude:.4g} m over the wavelength "
                             f"L = {wavelength:.4g} m (T = {w.period:g} s, depth {w.depth:g} m) is a steepness "
                             f"H/L = {2 * w.amplitude / wavelength:.4g}, past the breaking limit "
                             f"tanh(kd)/7 = {steepness:.4g} (Miche 1944)", file=file)
    _check_dt(case, turbine)


def _check_dt(case, turbine) -> None:
    dt = float(case.dt)
    if case.structure.elastic_blades:
        from fowt.struct.beam import BladeBeam

        beam = BladeBeam(turbine.blade_structure, hub_radius=turbine.geometry.hub_radius,
                         n_elements=case.structure.n_elements)
        modes = beam.modes(COUPLED_BLADE_MODES, rotor_speed=float(case.control.rotor_speed),
                           pitch=float(case.control.pitch))
        i = int(np.argmax(modes.frequencies))
        f = float(modes.frequencies[i])
        bound = 2.0 / (2.0 * np.pi * f)
        if dt > bound:
            raise InputError("dt_s", dt, f"<= {bound:.4g} s, the stability limit omega dt <= 2 of the explicit "
                             f"coupling at the highest blade mode it carries ({modes.kinds[i]}, {f:.4g} Hz)",
                             file=case.file)
    if case.control.enabled and case.control.controller in turbine.controllers:
        wc = float(turbine.controller(case.control.controller).corner_frequency)
        if wc > 0 and dt >= np.pi / wc:
            raise InputError("dt_s", dt, f"< {np.pi / wc:.4g} s: the controller's generator-speed filter corner "
                             f"({wc:.4g} rad/s) must lie below the Nyquist frequency pi/dt", file=case.file)
