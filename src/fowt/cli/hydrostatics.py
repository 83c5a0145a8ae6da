"""``fowt hydrostatics``: displaced volume, centre of buoyancy and hydrostatic restoring of a platform hull
(triangle mesh of the platform definition). C44/C55 are the hydrostatic part only; ``--turbine`` adds the
weight term -m g z_g of the whole system (platform + tower + rotor-nacelle assembly) as ``C44_system``."""

from __future__ import annotations



def register(subparsers) -> None:
    p = subparsers.add_parser("hydrostatics", help="hull volume, centre of buoyancy and restoring matrix",
                              description=__doc__)
    p.add_argument("--platform", default="oc3hywind", help="platform preset (default oc3hywind)")
    p.add_argument("--facets", type=int, default=64, help="facets around the hull (default 64)")
    p.add_argument("--turbine", default=None, help="also give the system restoring with this turbine's weight")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from fowt.cases.platform import platform as get_platform
    from fowt.cli import drop_noise, print_json
    from fowt.hydro.hydrostatics import gravity_restoring, hydrostatics, platform_mesh

    plat = get_platform(args.platform)
    hs = hydrostatics(platform_mesh(plat, args.facets), plat.rho, plat.g)
    C = drop_noise(hs.restoring)   # the mesh integrals' round-off (1e-12 of the diagonal) dropped
    out = {"volume_m3": hs.volume, "centre_of_buoyancy_m": hs.centre_of_buoyancy.tolist(),
           "waterplane_area_m2": hs.waterplane_area, "C33": C[2, 2], "C44": C[3, 3], "C55": C[4, 4],
           "restoring": C.tolist()}
    if args.turbine:
        from fowt.cases.platform import rigid_components
        from fowt.cases.presets import turbine as get_turbine
        from fowt.struct.rigid import combine_mass

        mp = combine_mass(rigid_components(get_turbine(args.turbine), plat))
        Cs = C + gravity_restoring(mp.mass, mp.cm, plat.g)
        out.update({"system_mass_kg": mp.mass, "system_cm_m": mp.cm.tolist(), "C44_system": Cs[3, 3],
                    "C55_system": Cs[4, 4]})
    if args.json:
        print_json(out)
        return 0
    print(f"platform {args.platform}: volume {hs.volume:.2f} m^3, centre of buoyancy "
          f"({', '.join(f'{c:.4f}' for c in hs.centre_of_buoyancy)}) m, waterplane {hs.waterplane_area:.3f} m^2")
    print(f"  C33 {C[2, 2]:.6g} N/m, C44 {C[3, 3]:.6g} N m/rad, C55 {C[4, 4]:.6g} N m/rad (hydrostatic only)")
    if args.turbine:
        print(f"  with {args.turbine} weight: C44 {out['C44_system']:.6g}, C55 {out['C55_system']:.6g} N m/rad")
    return 0
