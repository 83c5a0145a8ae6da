"""``fowt foam CASE -o DIR``: write the OpenFOAM case of a coupled run; ``fowt foam build-adapter``: compile
the fowtActuatorSource fvOption against the installed OpenFOAM (Debian's package or a sourced one).

CASE is a fowt case directory (``case.yaml``: turbine, wind, rotor speed and pitch, dt, duration, waves; an
optional ``foam.yaml`` beside it sets the CFD-only fields of :class:`fowt.cases.foam.FoamCaseSpec`) or a YAML
file of those fields; options on the command line override both. Without CASE: NREL 5-MW at 11.4 m/s and
12.1 rpm, fixed, rigid, in the full-size reference domain. The output holds the OpenFOAM case and the fowt
case (``case.yaml``, model external) that ``fowt couple`` runs against it.
"""

from __future__ import annotations

import math

from fowt.errors import InputError


def register(subparsers) -> None:
    p = subparsers.add_parser("foam", help="write an OpenFOAM case (or: foam build-adapter)",
                              description=__doc__)
    p.add_argument("case", nargs="?", default=None, metavar="CASE",
                   help="YAML case file or directory, or the word build-adapter")
    p.add_argument("-o", "--out", help="output case directory")
    p.add_argument("--overwrite", "--force", dest="overwrite", action="store_true",
                   help="overwrite a non-empty output directory (--force: the old name)")
    p.add_argument("--variant", choices=("single", "vof"), help="pimpleFoam single phase or interFoam VOF")
    p.add_argument("--turbine", help="turbine preset or OpenFAST deck (.fst)")
    p.add_argument("--wind", type=float, help="inflow wind speed, m/s")
    p.add_argument("--rpm", type=float, help="rotor speed, rpm")
    p.add_argument("--pitch", type=float, help="blade pitch, deg")
    p.add_argument("--scale", type=float, help="factor on the 784 x 384 x 504 m reference domain")
    p.add_argument("--cell-size", type=float, dest="cell_size", help="background cell size, m")
    p.add_argument("--refine", type=int, dest="rotor_refinement", help="refinement levels around rotor/wake")
    p.add_argument("--dt", type=float, help="time step, s")
    p.add_argument("--steps", type=int, dest="n_steps", help="number of coupled steps")
    p.add_argument("--np", type=int, dest="n_procs", help="MPI ranks for decomposeParDict")
    p.add_argument("--decomposition", choices=("simple", "hierarchical"))
    p.add_argument("--transport", choices=("file", "socket"))
    p.add_argument("--mesh", action="store_true", help="also run Allrun.pre (blockMesh, refineMesh, "
                   "checkMesh) with the installed OpenFOAM")
    p.add_argument("--prefix", help="build-adapter: install prefix (default ~/.local/share/fowt/openfoam)")
    p.add_argument("--jobs", type=int, help="build-adapter: parallel compile jobs")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=_main)


def _main(args) -> int:
    from fowt.cli import print_json

    if args.case == "build-adapter":
        from fowt.coupling.openfoam import build_adapter

        return build_adapter(args.prefix, args.jobs)
    from fowt.cases.foam import load_spec, spec_with, write_foam_case

    if not args.out:
        raise InputError("-o", None, "an output directory for the OpenFOAM case")
    spec, case = load_spec(args.case)
    changes = {k: getattr(args, k) for k in ("variant", "turbine", "scale", "cell_size", "rotor_refinement",
                                             "dt", "n_steps", "n_procs", "decomposition", "transport")
               if getattr(args, k) is not None}
    if args.wind is not None:
        changes["wind_speed"] = args.wind
    if args.rpm is not None:
        changes["rotor_speed"] = args.rpm * math.pi / 30
    if args.pitch is not None:
        changes["pitch"] = math.radians(args.pitch)
    spec = spec_with(spec, case, **changes)
    root = write_foam_case(spec, args.out, overwrite=args.overwrite, case=case)
    summary = {"case": str(root), "solver": spec.solver, "cells_background": list(spec.cells),
               "finest_cell": spec.finest_cell, "eps": spec.kernel_eps, "dt": spec.dt, "steps": spec.n_steps,
               "domain_min": spec.domain[0], "domain_max": spec.domain[1]}
    if args.mesh:
        from fowt.coupling.openfoam import run_mesh

        summary["checkMesh"] = run_mesh(root)
    if args.json:
        print_json(summary)
    else:
        print(f"fowt foam: wrote {spec.solver} case {root} (background {spec.cells}, finest cell "
              f"{spec.finest_cell:g} m); next: {root}/Allrun or `fowt couple {root}`")
    return 0
