"""After an LES run: the flow fields as VTK and a PNG summary (:func:`write_les_outputs`)."""

from __future__ import annotations

import numpy as np

from fowt.coupling.les.flow import LESFlow
from fowt.errors import InputError


def write_les_outputs(sim, out_dir, run_path=None) -> dict:
    """After an LES run: the flow fields as VTK (``flow.vtr``: U, p and, when averaged, UMean and UPrime2Mean)
    and a PNG summary (``summary.png``: loads, platform motions, hub-height wake), both atomic. Returns the
    paths and the kernel report."""
    from pathlib import Path

    out = Path(out_dir)
    flow = sim.flow
    if not isinstance(flow, LESFlow):
        raise InputError("model", sim.case.model, "a run on the built-in LES (model: les)")
    g = sim.rotor.turbine.geometry
    D = 2.0 * g.tip_radius
    if flow._obs is not None:          # where the rotor is now (the platform has moved it)
        hub = tuple(float(v) for v in flow._obs.hub)
    else:
        hub = (float(g.overhang * np.cos(g.shaft_tilt)), 0.0, float(g.hub_height))
    chord = np.tile(sim.rotor.sections.chord, sim.rotor.n_blades)
    report = flow.kernel_report(chord=chord)
    meta = {"rotor_diameter_m": D, "hub_position_m": np.array(hub), "u_inf_mps": float(sim.case.wind.speed)}
    sponge = getattr(flow.solver, "sponge", None)
    if sponge is not None:             # fowt wake flags stations inside the outlet relaxation layer
        meta["sponge_start_m"] = float(sponge.x_start)
    vtk = flow.write_vtk(out / "flow.vtr", meta=meta)
    png = summary_figure(run_path or out / "run.h5", flow, out / "summary.png", D=D, hub=hub)
    return {"vtk": str(vtk), "png": str(png), "kernel": report}


def summary_figure(run_path, flow: LESFlow, path, *, D: float, hub) -> str:
    """Loads (rotor and generator power, thrust), platform motions (surge, heave, pitch) and the hub-height
    wake (time-mean streamwise velocity, or the last field) of an LES run in one PNG, written atomically."""
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fowt.coupling.output import read_run

    r = read_run(run_path)
    t = r.time
    fig, ax = plt.subplots(2, 2, figsize=(13, 8), layout="constrained")
    a = ax[0, 0]
    a.plot(t, r["rotor_power_W"] / 1e6, label="rotor (aerodynamic) power")
    a.plot(t, r["gen_power_W"] / 1e6, label="generator power")
    a.set_xlabel("time (s)")
    a.set_ylabel("power (MW)")
    a2 = a.twinx()
    a2.plot(t, r["rotor_thrust_N"] / 1e3, color="tab:red", lw=0.8, label="thrust")
    a2.set_ylabel("thrust (kN)")
    a.legend(loc="lower left", fontsize=8)
    a2.legend(loc="lower right", fontsize=8)
    a.set_title("rotor loads")
    a = ax[0, 1]
    names = [n for n in ("platform_surge_m", "platform_heave_m") if n in r.channels]
    for n in names:
        a.plot(t, r[n], label=n.replace("platform_", "").replace("_m", " (m)"))
    if "platform_pitch_deg" in r.channels:
        a.plot(t, r["platform_pitch_deg"], label="pitch (deg)")
    a.set_xlabel("time (s)")
    a.set_ylabel("displacement (m) / angle (deg)")
    a.set_title("platform motions")
    if names:
        a.legend(fontsize=8)
    a = ax[1, 0]
    a.plot(t, r["rotor_speed_rpm"], label="rotor speed (rpm)")
    a.plot(t, r["blade_pitch_deg"], label="blade pitch (deg)")
    a.plot(t, r["inflow_u_mps"], label="monitor wind u (m/s)")
    a.set_xlabel("time (s)")
    a.set_ylabel("rpm / deg / m/s")
    a.set_title("controller and inflow")
    a.legend(fontsize=8)
    a = ax[1, 1]
    fld = flow.fields()
    name = "UMean" if "UMean" in fld.arrays else "U"
    k = int(np.argmin(np.abs(fld.z - hub[2])))
    u = fld.arrays[name][:, :, k, 0]
    m = a.pcolormesh((fld.x - hub[0]) / D, (fld.y - hub[1]) / D, u.T, shading="auto", cmap="viridis")
    fig.colorbar(m, ax=a, label=f"{'time-mean ' if name == 'UMean' else ''}u (m/s)")
    a.plot([0, 0], [-0.5, 0.5], color="w", lw=2, label="rotor")
    a.set_aspect("equal")
    a.set_xlabel("(x - x_hub) / D (-)")
    a.set_ylabel("(y - y_hub) / D (-)")
    a.set_title(f"wake at hub height z = {fld.z[k]:.0f} m ({'mean' if name == 'UMean' else 'instantaneous'})")
    a.legend(fontsize=8, loc="upper right")
    fig.suptitle(f"fowt built-in LES: {Path(str(run_path)).parent.name or 'run'} (dx = {flow.grid.dx:.2f} m)")
    from fowt.io import atomic_write

    path = Path(path)
    try:
        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110))
    finally:
        plt.close(fig)
    return str(path)
