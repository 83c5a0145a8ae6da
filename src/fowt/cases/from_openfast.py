"""A whole OpenFAST model as a fowt case: ``fowt new --from-openfast MODEL.fst -o case/``.

Reads, through openfast-io (:func:`fowt.cases.openfast.read_fst`), the ``.fst`` and every file it names:

* ElastoDyn: platform mass, centre of mass and inertia, tower base, initial conditions (platform pose, rotor
  speed, blade pitch, azimuth), DOF switches; the turbine itself stays the deck (``turbine:`` names the .fst,
  loaded by :func:`fowt.cases.openfast.load_openfast`);
* InflowWind: steady / power-law wind (WindType 1) or a TurbSim full field (WindType 3);
* SeaState (or an older HydroDyn's wave section): still water, regular Airy, JONSWAP / Pierson-Moskowitz;
* HydroDyn: joints, cylindrical members, the simple / depth / member coefficient tables, joint axial
  coefficients, additional linear loads (AddF0, AddCLin, AddBLin), WAMIT files (.1, .3, .hst): the potential-flow
  paths and the dimensional hydrostatic matrix are carried in the platform file under ``hydro`` for the
  potential-flow model; for the strip model the potential-flow members (PropPot) get the transverse and axial
  added-mass coefficients that reproduce the WAMIT zero-frequency surge and heave added mass (as the OC3 preset's);
* MAP++ (line dictionary, nodes, lines, ``repeat`` option) or MoorDyn (``fowt.cases.moordyn_deck``);
* ServoDyn: the Bladed-style DISCON library (DLL_FileName) and its input file (DLL_InFile).

It writes ``case.yaml`` and ``platform.yaml`` (:func:`fowt.cases.platform.platform_to_dict`). Everything the deck
switches on that fowt does not model is returned in ``not_modelled``, printed and stored (platform.yaml and
a comment block at the end of case.yaml), never silently dropped. Bad decks are :class:`InputError` naming the
file, the line and the value.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fowt.errors import InputError

PLATFORM_FILE = "platform.yaml"


@dataclass
class DeckModel:
    """What :func:`read_openfast_model` found: the case (file units dict), the platform and the notes."""

    case: dict
    platform: object | None
    not_modelled: list = field(default_factory=list)
    notes: list = field(default_factory=list)


def _num(d: dict, key: str, default=None, *, file=None) -> float:
    x = d.get(key, default)
    if isinstance(x, str) and x.strip('"').lower() == "default":
        x = default
    try:
        return float(x)
    except (TypeError, ValueError):
        raise InputError(key, x, "a number", file=file) from None


def _flag(x) -> bool:
    if isinstance(x, str):
        return x.strip().lower() in ("true", "t", "1")
    return bool(x)


def _row_line(path: str | os.PathLike, section: str, first: str) -> int | None:
    """1-based line number in ``path`` of the first row after a line containing ``section`` whose first word is
    ``first`` (a table row of an OpenFAST deck), or None."""
    try:
        lines = Path(path).read_text(errors="replace").splitlines()
    except OSError:
        return None
    inside = False
    for i, line in enumerate(lines):
        if section.lower() in line.lower():
            inside = True
            continue
        if inside:
            words = line.split()
            if words and words[0].strip('"').lower() == str(first).lower():
                return i + 1
    return None


def _rel(path: str | os.PathLike, start: str | os.PathLike) -> str:
    try:
        return os.path.relpath(str(path), str(start))
    except ValueError:  # another drive
        return str(path)


# ---------------------------------------------------------------------------------------------------------------
# WAMIT files
# ---------------------------------------------------------------------------------------------------------------

def _wamit_zero_frequency_added_mass(path: str, rho: float, ulen: float = 1.0):
    """(A at zero frequency, or at the longest period when the file has no PER = -1 rows; A_inf) of a WAMIT .1
    file, dimensional (:func:`fowt.hydro.potential.read_wamit_1`, the one WAMIT reader)."""
    from fowt.hydro.potential import read_wamit_1

    _, A, _, a_inf, a_0 = read_wamit_1(path, rho=rho, ulen=ulen)
    return (a_0 if a_0 is not None else A[0]), a_inf


# ---------------------------------------------------------------------------------------------------------------
# HydroDyn members
# ---------------------------------------------------------------------------------------------------------------

def _hydrodyn_members(hd: dict, hd_file: str, notes: list, not_modelled: list):
    """Members of a HydroDyn deck (cylindrical; coefficient models 1, 2, 3), joint axial coefficients applied to
    the member ends at each joint."""
    from fowt.cases.platform import Member

    ids = [int(x) for x in hd.get("JointID", [])]
    pos = {i: (float(x), float(y), float(z)) for i, x, y, z in zip(ids, hd["Jointxi"], hd["Jointyi"], hd["Jointzi"])}
    axid = {i: int(a) for i, a in zip(ids, hd.get("JointAxID", [1] * len(ids)))}
    axc = {int(i): (float(cd), float(ca)) for i, cd, ca in zip(hd.get("AxCoefID", []), hd.get("AxCd", []),
                                                                hd.get("AxCa", []))}
    props = {int(i): float(d) for i, d in zip(hd.get("CylPropSetID", hd.get("PropSetID", [])),
                                              hd.get("CylPropD", hd.get("PropD", [])))}
    by_member = {}
    for k, mid in enumerate(hd.get("MemberID_HydCCyl", hd.get("MemberID_HydC", [])) or []):
        def col(name):
            arr = hd.get(f"CylMember{name}", hd.get(f"Member{name}", []))
            return float(arr[k]) if k < len(arr) else 0.0
        by_member[int(mid)] = {"cd": 0.5 * (col("Cd1") + col("Cd2")), "ca": 0.5 * (col("Ca1") + col("Ca2")),
                               "axcd": 0.5 * (col("AxCd1") + col("AxCd2")), "axca": 0.5 * (col("AxCa1") + col("AxCa2"))}
    members = []
    n = int(hd.get("NMembers", 0))
    for k in range(n):
        mid = int(hd["MemberID"][k])
        geom = int(hd.get("MSecGeom", [1] * n)[k])
        line = _row_line(hd_file, "MEMBERS", mid)
        where = f"line {line}" if line else f"MemberID {mid}"
        if geom != 1:
            raise InputError(f"{where} (MSecGeom)", geom, "a cylindrical member (MSecGeom = 1): fowt's strips are "
                             "circular", file=hd_file)
        ends = []
        for col in ("MJointID1", "MJointID2"):
            j = int(hd[col][k])
            if j not in pos:
                raise InputError(f"{where} ({col} of member {mid})", j,
                                 f"a JointID of the MEMBER JOINTS table ({', '.join(map(str, ids))})", file=hd_file)
            ends.append(j)
        dia = []
        for col in ("MPropSetID1", "MPropSetID2"):
            ps = int(hd[col][k])
            if ps not in props:
                raise InputError(f"{where} ({col} of member {mid})", ps,
                                 f"a PropSetID of the member cross-section table ({', '.join(map(str, props))})",
                                 file=hd_file)
            dia.append(props[ps])
        a, b = pos[ends[0]], pos[ends[1]]
        mod = int(hd["MCoefMod"][k])
        if mod == 1:
            cd, ca = _num(hd, "CylSimplCd", hd.get("SimplCd", 0.0)), _num(hd, "CylSimplCa", hd.get("SimplCa", 0.0))
            axcd = _num(hd, "CylSimplAxCd", hd.get("SimplAxCd", 0.0))
            axca = 0.0   # the simple table's SimplAxCa acts on member ends in HydroDyn only with end effects on;
            # fowt's end effects are the joints' (AxCoefID) ones
        elif mod == 2:
            zmid = 0.5 * (a[2] + b[2])
            dz = np.asarray(hd.get("CylDpth", hd.get("Dpth", [])), float)
            if dz.size == 0:
                raise InputError(f"{where} (MCoefMod of member {mid})", 2, "a depth-based coefficient table "
                                 "(NCoefDpthCyl > 0)", file=hd_file)
            zs = -dz
            order = np.argsort(zs)
            cd = float(np.interp(zmid, zs[order], np.asarray(hd.get("CylDpthCd", hd.get("DpthCd")), float)[order]))
            ca = float(np.interp(zmid, zs[order], np.asarray(hd.get("CylDpthCa", hd.get("DpthCa")), float)[order]))
            axcd = axca = 0.0
        elif mod == 3:
            if mid not in by_member:
                raise InputError(f"{where} (MCoefMod of member {mid})", 3, "a row for this MemberID in the "
                                 "member-based coefficient table", file=hd_file)
            c = by_member[mid]
            cd, ca, axcd, axca = c["cd"], c["ca"], c["axcd"], 0.0
        else:
            raise InputError(f"{where} (MCoefMod of member {mid})", mod, "1, 2 or 3", file=hd_file)
        axial = []
        for j in ends:
            jcd, jca = axc.get(axid.get(j, 1), (0.0, 0.0))
            axial.append((max(jcd, axcd), max(jca, axca)))
        pot = _flag(hd.get("PropPot", [False] * n)[k])
        members.append(Member(a=a, b=b, diameter_a=dia[0], diameter_b=dia[1], cd=max(cd, 0.0), ca=max(ca, 0.0),
                              axial_a=axial[0], axial_b=axial[1], potential=pot, name=str(mid)))
    if int(hd.get("NFillGroups", 0) or 0):
        not_modelled.append(f"HydroDyn filled members ({hd.get('NFillGroups')} fill groups): the flooded water's "
                            "buoyancy and inertia are not modelled (put ballast into ElastoDyn PtfmMass)")
    if int(hd.get("NMGDepths", 0) or 0):
        not_modelled.append("HydroDyn marine growth (NMGDepths > 0)")
    if np.any(np.asarray(hd.get("AddBQuad", np.zeros((6, 6))), float) != 0):
        not_modelled.append("HydroDyn additional quadratic damping AddBQuad")
    return members


def _calibrate_potential_members(members, A0: np.ndarray, rho: float, notes: list):
    """Transverse Ca of the potential-flow members and axial Ca at their joints so that the strip model's
    undisplaced surge and heave added mass equal the WAMIT zero-frequency A11 and A33 (both linear in the
    coefficients)."""
    import dataclasses

    from fowt.cases.platform import Platform
    from fowt.hydro.members import MemberHull

    pot = [m.potential for m in members]
    if not any(pot):
        return members

    def build(ca, cax):
        out = []
        for m, p in zip(members, pot):
            if p:
                m = dataclasses.replace(m, ca=ca, axial_a=(m.axial_a[0], cax), axial_b=(m.axial_b[0], cax))
            out.append(m)
        return tuple(out)

    def added(ms):
        pl = Platform(name="cal", mass=1.0, cm=(0, 0, 0), inertia=(1, 1, 1), hull_z=(), hull_diameter=(), cd=0,
                      ca=0, members=ms, water_depth=1e6, rho=rho)
        A = MemberHull(pl, None, strip_length=1.0).added_mass(np.zeros(6))
        return A[0, 0], A[2, 2]

    a0, _ = added(build(0.0, 0.0))
    a1, _ = added(build(1.0, 0.0))
    ca = (A0[0, 0] - a0) / (a1 - a0) if a1 > a0 else 0.0
    _, z0 = added(build(ca, 0.0))
    _, z1 = added(build(ca, 1.0))
    cax = (A0[2, 2] - z0) / (z1 - z0) if z1 > z0 else 0.0
    ca, cax = max(float(ca), 0.0), max(float(cax), 0.0)
    notes.append(f"potential-flow members: transverse Ca = {ca:.6g}, axial Ca = {cax:.6g} reproduce the WAMIT "
                 f"zero-frequency A11 = {A0[0, 0]:.6g} kg and A33 = {A0[2, 2]:.6g} kg")
    return build(ca, cax)


# ---------------------------------------------------------------------------------------------------------------
# MAP++
# ---------------------------------------------------------------------------------------------------------------

def _map_mooring(mp: dict, map_file: str, depth: float, rho: float, g: float):
    from fowt.cases.platform import MooringLineType, MooringSystemDefinition

    names = mp.get("LineType") or []
    types = []
    for k in range(len(mp.get("Diam", []))):
        types.append(MooringLineType(length=1.0, diameter=float(mp["Diam"][k]),
                                     mass_per_length=float(mp["MassDenInAir"][k]), ea=float(mp["EA"][k]),
                                     seabed_friction=max(float(mp.get("CB", [0.0])[k]), 0.0),
                                     cd_normal=max(float(mp.get("Cdn", [1.6])[k]), 0.0) if float(
                                         mp.get("Cdn", [1.6])[k]) >= 0 else 1.6,
                                     cd_tangential=max(float(mp.get("Cdt", [0.1])[k]), 0.0)))
    nodes = {}
    for k, node in enumerate(mp.get("Node", [])):
        kind = str(mp["Type"][k]).lower()
        z = mp["Z"][k]
        zf = -depth if str(z).strip().lower() == "depth" else float(z)
        nodes[int(node)] = (kind, np.array([float(mp["X"][k]), float(mp["Y"][k]), zf]))
    fair, anch, lines, rows = [], [], [], []
    for k, ln in enumerate(mp.get("Line", [])):
        na, nf = int(mp["NodeAnch"][k]), int(mp["NodeFair"][k])
        for nd, role in ((na, "NodeAnch"), (nf, "NodeFair")):
            if nd not in nodes:
                raise InputError(f"line {_row_line(map_file, 'LINE PROPERTIES', ln) or '?'} ({role} of line {ln})",
                                 nd, f"a node of the NODE PROPERTIES table ({', '.join(map(str, nodes))})",
                                 file=map_file)
        (ka, pa), (kf, pf) = nodes[na], nodes[nf]
        if ka == "connect" or kf == "connect":
            raise InputError(f"line {_row_line(map_file, 'LINE PROPERTIES', ln) or '?'} (line {ln})", "connect node",
                             "lines from a fixed anchor to a vessel fairlead (fowt's quasi-static lines have no "
                             "connection nodes)", file=map_file)
        if ka != "fix":
            (ka, pa), (kf, pf), na, nf = (kf, pf), (ka, pa), nf, na
        if pa[2] >= pf[2]:
            row = _row_line(map_file, "NODE PROPERTIES", na)
            raise InputError(f"line {row or '?'} (anchor node {na} of mooring line {ln})", f"Z = {pa[2]:g} m",
                             f"an anchor below its fairlead (fairlead node {nf} at Z = {pf[2]:g} m)", file=map_file)
        if pa[2] < -depth - 1e-6:
            row = _row_line(map_file, "NODE PROPERTIES", na)
            raise InputError(f"line {row or '?'} (anchor node {na} of mooring line {ln})", f"Z = {pa[2]:g} m",
                             f"an anchor at or above the seabed (depth {depth:g} m)", file=map_file)
        lt = mp.get("LineTypeOfLine", [None] * len(mp["Line"]))[k] if "LineTypeOfLine" in mp else None
        t = types[names.index(lt)] if lt in names else types[0]
        import dataclasses

        lines.append(dataclasses.replace(t, length=float(mp["UnstrLen"][k])))
        fair.append(pf)
        anch.append(pa)
        rows.append(ln)
    # option "repeat a1 a2 ...": copies of every line turned by each angle (deg) about z (MAP++ manual)
    repeat = []
    for opt in mp.get("Option") or []:
        words = [str(x) for x in (opt if isinstance(opt, (list, tuple)) else str(opt).split())]
        if words and words[0].lower() == "repeat":
            repeat.extend(float(x) for x in words[1:])
    base = list(zip(lines, fair, anch))
    for ang in repeat:
        c, s = np.cos(np.deg2rad(ang)), np.sin(np.deg2rad(ang))
        R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        for ln, pf, pa in base:
            lines.append(ln)
            fair.append(R @ pf)
            anch.append(R @ pa)
    try:
        return MooringSystemDefinition(lines=tuple(lines), fairleads=np.array(fair), anchors=np.array(anch),
                                       water_depth=depth, rho=rho, g=g)
    except InputError as exc:
        raise InputError(exc.field, exc.value, exc.expected, file=map_file) from None


def _moordyn_mooring(md_file: str):
    try:
        from fowt.cases.moordyn_deck import read_moordyn_input
    except ImportError:
        raise InputError("MooringFile", md_file, "a MAP++ deck (the MoorDyn reader fowt.cases.moordyn_deck is not "
                         "installed in this build)", file=md_file) from None
    return read_moordyn_input(md_file)


# ---------------------------------------------------------------------------------------------------------------
# the whole model
# ---------------------------------------------------------------------------------------------------------------

#: keys of the .fst that name module input files
FST_FILE_KEYS = ("EDFile", "BDBldFile(1)", "BDBldFile(2)", "BDBldFile(3)", "InflowFile", "AeroFile", "ServoFile",
                 "SeaStFile", "HydroFile", "SubFile", "MooringFile", "IceFile", "SoilFile")


def check_named_files(fst: Path) -> None:
    """Every module file the .fst names exists (openfast-io skips some missing ones silently): an InputError
    naming the .fst, the line and the file otherwise."""
    if not fst.is_file():
        raise InputError("fst", str(fst), "an existing OpenFAST main input file (.fst)", file=str(fst))
    for n, line in enumerate(fst.read_text(errors="replace").splitlines(), 1):
        w = line.split()
        if len(w) >= 2 and w[1] in FST_FILE_KEYS:
            name = w[0].strip('"')
            if name.lower() in ("unused", "none", ""):
                continue
            if not (fst.parent / name).is_file():
                raise InputError(f"line {n} ({w[1]})", name, "an existing file (relative to the .fst's directory)",
                                 file=str(fst))


@dataclass
class _DeckReading:
    """The state shared by the section readers of :func:`read_openfast_model`: the deck, the case being filled,
    and the lists of what is not modelled and of notes (in the order they are found)."""

    fst: Path
    case_dir: Path
    vt: dict
    data: dict
    not_modelled: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    g: float = 9.80665
    rho_w: float = 1025.0
    depth: float = 0.0

    @property
    def base(self) -> Path:
        """The .fst's directory (module file names are relative to it)."""
        return self.fst.parent

    @property
    def F(self) -> dict:
        """The .fst's own settings."""
        return self.vt["Fst"]


def _read_fst_settings(r: _DeckReading) -> None:
    """Name, duration and step, the environment and the module switches of the .fst."""
    F, data = r.F, r.data
    data["name"] = r.fst.stem
    data["description"] = f"read from {r.fst.name} by fowt new --from-openfast"
    data["turbine"] = _rel(r.fst, r.case_dir)
    tmax, dt = _num(F, "TMax", 300.0), _num(F, "DT", 0.01)
    if abs(tmax / dt - round(tmax / dt)) < 1e-6 * max(1.0, tmax / dt):
        data["duration_s"], data["dt_s"] = tmax, dt
    else:
        data["duration_s"] = tmax
        r.notes.append(f"DT = {dt} s does not divide TMax: the case keeps dt_s = {data['dt_s']}")
    r.g, r.rho_w, r.depth = _num(F, "Gravity", 9.80665), _num(F, "WtrDens", 1025.0), _num(F, "WtrDpth", 0.0)
    for key, off, what in (("CompSub", 0, "SubDyn substructure"), ("CompIce", 0, "ice loads"),
                           ("CompSoil", 0, "SoilDyn"), ("MHK", 0, "MHK turbine")):
        if int(_num(F, key, off)) != off:
            r.not_modelled.append(f"{what} ({key} = {F.get(key)})")
    if int(_num(F, "CompElast", 1)) != 1:
        r.not_modelled.append(f"CompElast = {F.get('CompElast')}: fowt's blades are its own Euler-Bernoulli beams "
                              "(from the ElastoDyn and BeamDyn blade files)")
    if int(_num(F, "NRotors", 1)) != 1:
        raise InputError("NRotors", F.get("NRotors"), "1 (one rotor)", file=str(r.fst))


def _read_elastodyn(r: _DeckReading) -> None:
    """ElastoDyn: DOF switches, initial conditions, platform reference point; BeamDyn blades named or not."""
    from fowt.cases.openfast import _path

    F, data, not_modelled = r.F, r.data, r.not_modelled
    ed_file = str(_path(r.base, F.get("EDFile")))
    ed = r.vt["ElastoDyn"]
    bd = [_path(r.base, F.get(f"BDBldFile({i})")) for i in (1, 2, 3)]
    if all(p is None for p in bd):
        not_modelled.append("elastic blades: the deck names no BeamDyn blade (ElastoDyn blades have no torsional "
                            "stiffness or sectional inertia, which fowt's blade beams need): the case runs rigid "
                            "blades (structure.elastic_blades: false); name BDBldFile(1) for elastic ones")
        data["structure"]["elastic_blades"] = False
    for dof in ("FlapDOF1", "FlapDOF2", "EdgeDOF", "DrTrDOF", "GenDOF", "PtfmSgDOF", "PtfmSwDOF", "PtfmHvDOF",
                "PtfmRDOF", "PtfmPDOF", "PtfmYDOF"):
        if dof in ed and not _flag(ed[dof]):
            not_modelled.append(f"ElastoDyn {dof} = False: fowt keeps this degree of freedom on")
    for dof, what in (("YawDOF", "nacelle-yaw degree of freedom"), ("TeetDOF", "teeter")):
        if _flag(ed.get(dof, False)):
            not_modelled.append(f"ElastoDyn {dof} = True: fowt has no {what}")
    if any(_flag(ed.get(d, False)) for d in ("TwFADOF1", "TwFADOF2", "TwSSDOF1", "TwSSDOF2")):
        not_modelled.append("ElastoDyn tower modes (TwFADOF*, TwSSDOF*): the floating platform carries the tower as "
                            "a rigid mass")
    data["control"]["rotor_speed_rpm"] = _num(ed, "RotSpeed", 12.1, file=ed_file)
    data["control"]["pitch_deg"] = _num(ed, "BlPitch1", 0.0, file=ed_file)
    data["control"]["azimuth_deg"] = _num(ed, "Azimuth", 0.0, file=ed_file)
    for key, name in (("PtfmSurge", "initial_surge_m"), ("PtfmSway", "initial_sway_m"), ("PtfmHeave", "initial_heave_m"),
                      ("PtfmRoll", "initial_roll_deg"), ("PtfmPitch", "initial_pitch_deg"), ("PtfmYaw", "initial_yaw_deg")):
        data["platform"][name] = _num(ed, key, 0.0, file=ed_file)
    for key in ("PtfmRefxt", "PtfmRefyt", "PtfmRefzt"):
        if _num(ed, key, 0.0) != 0.0:
            not_modelled.append(f"ElastoDyn {key} = {ed.get(key)}: fowt's platform reference point is at still "
                                "water on the centreline")


def _read_inflowwind(r: _DeckReading) -> None:
    """InflowWind: steady / power-law wind or a TurbSim full field."""
    from fowt.cases.openfast import _path

    F, data = r.F, r.data
    if int(_num(F, "CompInflow", 1)) != 1:
        return
    ifw = r.vt["InflowWind"]
    wt = int(_num(ifw, "WindType", 1))
    data["wind"]["direction_deg"] = _num(ifw, "PropagationDir", 0.0)
    if wt == 1:
        pl = _num(ifw, "PLExp", 0.0)
        data["wind"].update({"kind": "power_law" if pl > 0 else "steady", "speed_mps": _num(ifw, "HWindSpeed"),
                             "reference_height_m": _num(ifw, "RefHt", 90.0), "shear_exponent": pl})
    elif wt == 3:
        bts = ifw.get("FileName_BTS")
        data["wind"].update({"kind": "turbulent", "turbulence_file": _rel(bts, r.case_dir),
                             "turbulence_format": "bts"})
        if not Path(str(bts)).is_file():
            r.not_modelled.append(f"TurbSim file {bts} named by InflowWind is missing")
    else:
        raise InputError("WindType", wt, "1 (steady / power law) or 3 (TurbSim full field)",
                         file=str(_path(r.base, F.get("InflowFile"))))
    if _num(ifw, "VFlowAng", 0.0) != 0.0:
        r.not_modelled.append(f"InflowWind VFlowAng = {ifw.get('VFlowAng')} deg (upflow)")


def _read_aerodyn(r: _DeckReading) -> None:
    """AeroDyn: unsteady airfoils, tower potential flow, dynamic BEM."""
    ad = r.vt.get("AeroDyn") or {}
    if int(_num(r.F, "CompAero", 2)) == 2:
        if int(_num(ad, "UA_Mod", 0) if "UA_Mod" in ad else (2 if _flag(ad.get("AFAeroMod", 1) == 2) else 0)):
            r.not_modelled.append("AeroDyn unsteady airfoil aerodynamics (UA_Mod > 0): fowt uses static polars")
        if int(_num(ad, "TwrPotent", 0)) and not r.data["wind"].get("tower_shadow"):
            r.data["wind"]["tower_shadow"] = True
        if int(_num(ad, "DBEMT_Mod", 0) if "DBEMT_Mod" in ad else 0) > 0:
            r.notes.append("AeroDyn dynamic BEM: fowt's induction lag (wind.induction_time_constant_s) stands in")


def _read_servodyn(r: _DeckReading) -> None:
    """ServoDyn: the DISCON library and its input file, or the built-in controller; what it has beyond."""
    data, not_modelled = r.data, r.not_modelled
    if int(_num(r.F, "CompServo", 1)) != 1:
        data["control"]["enabled"] = False
        return
    sd = r.vt["ServoDyn"]
    if int(_num(sd, "PCMode", 0)) == 5 or int(_num(sd, "VSContrl", 0)) == 5:
        lib, infile = sd.get("DLL_FileName"), sd.get("DLL_InFile")
        data["control"].update({"enabled": True, "controller": "discon", "discon_library": _rel(lib, r.case_dir),
                                "discon_infile": _rel(infile, r.case_dir) if infile else ""})
        if not Path(str(lib)).is_file():
            not_modelled.append(f"the DISCON library {lib} named by ServoDyn DLL_FileName does not exist here: "
                                "point control.discon_library (or DLL_FileName) at one before running")
    else:
        data["control"]["enabled"] = int(_num(sd, "PCMode", 0)) != 0 or int(_num(sd, "VSContrl", 0)) != 0
        if data["control"]["enabled"]:
            not_modelled.append(f"ServoDyn PCMode = {sd.get('PCMode')}, VSContrl = {sd.get('VSContrl')}: the "
                                "built-in 'oc3' controller constants stand in")
    for k in ("NumBStC", "NumNStC", "NumTStC", "NumSStC"):
        if int(_num(sd, k, 0)):
            not_modelled.append(f"ServoDyn structural control ({k} = {sd.get(k)})")
    if int(_num(sd, "HSSBrMode", 0)):
        not_modelled.append("ServoDyn high-speed shaft brake")
    if int(_num(sd, "YCMode", 0)):
        not_modelled.append("ServoDyn nacelle-yaw control")


def _read_sea_state(r: _DeckReading) -> None:
    """SeaState (or an older HydroDyn's wave section): still water, regular Airy, JONSWAP / PM; current."""
    data = r.data
    ss = r.vt.get("SeaState") if int(_num(r.F, "CompSeaSt", 0)) == 1 else r.vt.get("HydroDyn")
    ss = ss or {}
    data["waves"]["depth_m"] = r.depth if r.depth > 0 else data["waves"]["depth_m"]
    wm = int(_num(ss, "WaveMod", 0)) if ss else 0
    if wm == 0:
        data["waves"]["kind"] = "none"
    elif wm in (1, 10):
        data["waves"].update({"kind": "airy", "amplitude_m": 0.5 * _num(ss, "WaveHs"), "period_s": _num(ss, "WaveTp"),
                              "ramp_s": 0.0})
    elif wm == 2:
        gamma = ss.get("WavePkShp")
        gval = "auto" if str(gamma).strip('"').lower() == "default" else float(gamma)
        data["waves"].update({"kind": "jonswap" if gval != 1.0 else "pierson_moskowitz", "hs_m": _num(ss, "WaveHs"),
                              "tp_s": _num(ss, "WaveTp"), "gamma": gval if gval != 1.0 else 3.3,
                              "wave_seed": int(abs(_num(ss, "WaveSeed1", 1))) % (2 ** 31)})
    else:
        data["waves"]["kind"] = "none"
        r.not_modelled.append(f"SeaState WaveMod = {wm} (fowt: still water, regular Airy/Stokes, JONSWAP, PM)")
    if ss:
        data["waves"]["heading_deg"] = _num(ss, "WaveDir", 0.0)
        if int(_num(ss, "CurrMod", 0)):
            r.not_modelled.append("SeaState current (CurrMod > 0)")
        if int(_num(ss, "WaveStMod", 0)):
            r.notes.append(f"SeaState WaveStMod = {ss.get('WaveStMod')}: fowt stretches the kinematics (Wheeler)")


def _read_potential_flow(r: _DeckReading, hd: dict, members: list) -> tuple[dict, list]:
    """HydroDyn's WAMIT files (PotMod = 1): the platform's ``hydro`` section and the strip members with the
    WAMIT-calibrated added mass; ({}, members) without potential flow."""
    hydro: dict = {}
    if int(_num(hd, "PotMod", 0)) != 1:
        return hydro, members
    data, notes, not_modelled, rho_w = r.data, r.notes, r.not_modelled, r.rho_w
    root = (hd.get("PotFile") or [""])[0]
    root = str(root).strip('"')
    ulen = float((hd.get("WAMITULEN") or [1.0])[0])
    files = {ext: f"{root}.{ext}" for ext in ("1", "3", "hst")}
    hydro = {"potential_file": root, "wamit_files": {k: v for k, v in files.items() if Path(v).is_file()},
             "wamit_ulen_m": ulen, "volume_m3": float((hd.get("PtfmVol0") or [0.0])[0])}
    if Path(files["hst"]).is_file():
        from fowt.hydro.potential import read_wamit_hst

        hydro["hst_restoring"] = read_wamit_hst(files["hst"], rho=rho_w, g=r.g, ulen=ulen).tolist()
    if Path(files["1"]).is_file():
        A0, A_inf = _wamit_zero_frequency_added_mass(files["1"], rho_w, ulen)
        hydro["added_mass_zero_frequency"] = A0.tolist()
        hydro["added_mass_infinite_frequency"] = A_inf.tolist()
        members = list(_calibrate_potential_members(members, A0, rho_w, notes))
    else:
        not_modelled.append(f"WAMIT {files['1']} missing: the potential-flow members have no added mass")
    if "hydro" in data and "wamit_root" in data["hydro"]:
        # the case's potential-flow section (fowt.hydro.potential): the files recorded, the strips kept
        data["hydro"]["wamit_root"] = _rel(root, r.case_dir)
        data["hydro"]["wamit_ulen_m"] = ulen
        not_modelled.append("HydroDyn potential flow (PotMod = 1): the case runs the strip model "
                            "(hydro.model: morison, WAMIT-calibrated added mass, no radiation damping or "
                            "WAMIT excitation); hydro.wamit_root names the WAMIT files, but fowt's "
                            "potential-flow model (hydro.model: hybrid) takes an axisymmetric hull so "
                            "far, not this deck's HydroDyn members")
    else:
        not_modelled.append("HydroDyn potential flow (PotMod = 1): radiation damping (memory) and the WAMIT "
                            "wave excitation are not applied by the strip model; the WAMIT files are "
                            "recorded in platform.yaml 'hydro' for the potential-flow model")
    return hydro, members


def _read_mooring(r: _DeckReading):
    """The mooring the .fst names: MAP++ lines, a MoorDyn deck (the case's mooring runs in MoorDyn), or None."""
    from fowt.cases.openfast import _path

    data, notes = r.data, r.notes
    mooring = None
    cm = int(_num(r.F, "CompMooring", 0))
    moor_file = str(_path(r.base, r.F.get("MooringFile")))
    if cm == 1:
        mooring = _map_mooring(r.vt["MAP"], moor_file, r.depth, r.rho_w, r.g)
        notes.append("mooring: MAP++ quasi-static lines -> fowt's quasi-static catenaries")
    elif cm == 3:
        mooring = _moordyn_mooring(moor_file)
        # a MoorDyn deck: the lines run in MoorDyn (as OpenFAST would), with a step dividing the case's
        n_md = int(np.ceil(float(data["dt_s"]) / 0.005 - 1e-9))
        data["mooring"].update({"model": "moordyn", "moordyn_file": _rel(moor_file, r.case_dir),
                                "dt_s": float(data["dt_s"]) / n_md})
        notes.append(f"mooring: MoorDyn deck -> mooring.model moordyn (dt_s {data['mooring']['dt_s']:.6g} s); "
                     "the quasi-static lines of the same definition remain available (mooring.model "
                     "quasi_static)")
    elif cm != 0:
        r.not_modelled.append(f"CompMooring = {cm} (fowt reads MAP++ and MoorDyn decks)")
    return mooring


def _read_platform(r: _DeckReading):
    """HydroDyn + ElastoDyn platform + mooring: the :class:`Platform`, or None for a bottom-fixed turbine."""
    from fowt.cases.openfast import _path
    from fowt.cases.platform import Platform

    F, data = r.F, r.data
    if int(_num(F, "CompHydro", 0)) != 1:
        data["platform"]["name"] = "fixed"
        if int(_num(F, "CompMooring", 0)):
            r.not_modelled.append("mooring without HydroDyn: the turbine is bottom-fixed in fowt")
        return None
    ed = r.vt["ElastoDyn"]
    ed_file = str(_path(r.base, F.get("EDFile")))
    hd = r.vt["HydroDyn"]
    hd_file = str(_path(r.base, F.get("HydroFile")))
    members = _hydrodyn_members(hd, hd_file, r.notes, r.not_modelled)
    if not members:
        raise InputError("NMembers", hd.get("NMembers"), "at least one HydroDyn member (fowt's platform is "
                         "its strips)", file=hd_file)
    hydro, members = _read_potential_flow(r, hd, members)
    for k in ("MnDrift", "NewmanApp", "DiffQTF", "SumQTF"):
        if int(_num(hd, k, 0)):
            r.not_modelled.append(f"HydroDyn second-order forces ({k} = {hd.get(k)})")
    mooring = _read_mooring(r)
    addf0 = np.asarray(hd.get("AddF0", np.zeros(6)), float).reshape(-1)[:6]
    try:
        plat = Platform(
            name=r.fst.stem, mass=_num(ed, "PtfmMass", file=ed_file),
            cm=(_num(ed, "PtfmCMxt", 0.0), _num(ed, "PtfmCMyt", 0.0), _num(ed, "PtfmCMzt", file=ed_file)),
            inertia=[[_num(ed, "PtfmRIner"), _num(ed, "PtfmXYIner", 0.0), _num(ed, "PtfmXZIner", 0.0)],
                     [_num(ed, "PtfmXYIner", 0.0), _num(ed, "PtfmPIner"), _num(ed, "PtfmYZIner", 0.0)],
                     [_num(ed, "PtfmXZIner", 0.0), _num(ed, "PtfmYZIner", 0.0), _num(ed, "PtfmYIner")]],
            hull_z=(), hull_diameter=(), cd=0.0, ca=0.0, members=tuple(members),
            additional_damping=np.asarray(hd.get("AddBLin", np.zeros((6, 6))), float).reshape(6, 6),
            additional_stiffness=np.asarray(hd.get("AddCLin", np.zeros((6, 6))), float).reshape(6, 6),
            additional_force=addf0, water_depth=r.depth, rho=r.rho_w, g=r.g,
            tower_base=_num(ed, "TowerBsHt", 0.0), mooring=mooring, source=str(r.fst), hydro=hydro)
    except InputError as exc:
        if exc.file is None:
            raise InputError(exc.field, exc.value, exc.expected, file=hd_file) from None
        raise
    data["platform"]["name"] = PLATFORM_FILE
    return plat


def read_openfast_model(fst: str | os.PathLike, case_dir: str | os.PathLike) -> DeckModel:
    """The fowt case (file-unit dict) and platform of an OpenFAST model; paths in the case relative to
    ``case_dir``."""
    from fowt.cases.case import Case
    from fowt.cases.openfast import read_fst

    fst = Path(fst).resolve()
    case_dir = Path(case_dir).resolve()
    check_named_files(fst)
    r = _DeckReading(fst=fst, case_dir=case_dir, vt=read_fst(fst), data=Case().to_dict())
    _read_fst_settings(r)
    _read_elastodyn(r)
    _read_inflowwind(r)
    _read_aerodyn(r)
    _read_servodyn(r)
    _read_sea_state(r)
    plat = _read_platform(r)
    return DeckModel(case=r.data, platform=plat, not_modelled=r.not_modelled, notes=r.notes)


def write_case_from_openfast(fst: str | os.PathLike, case_dir: str | os.PathLike, *, force: bool = False) -> DeckModel:
    """Read the model and write ``case.yaml`` (+ ``platform.yaml``) into ``case_dir``; returns the model (its
    ``not_modelled`` list is also at the end of case.yaml and in platform.yaml)."""
    import yaml

    from fowt.cases.case import CASE_FILE, from_dict
    from fowt.cases.platform import platform_to_dict
    from fowt.io import atomic_write

    d = Path(case_dir)
    if (d / CASE_FILE).exists() and not force:
        raise InputError("output", str(d / CASE_FILE), "a directory without a case.yaml (or pass --overwrite)")
    d.mkdir(parents=True, exist_ok=True)
    model = read_openfast_model(fst, d)
    case = from_dict(model.case, file=str(d / CASE_FILE))      # validated before anything is written
    if model.platform is not None:
        pdata = platform_to_dict(model.platform)
        pdata["not_modelled"] = list(model.not_modelled)
        atomic_write(d / PLATFORM_FILE, "# fowt platform file written by fowt new --from-openfast (SI units)\n"
                     + yaml.safe_dump(pdata, sort_keys=False, width=120, default_flow_style=None))
    text = case.to_yaml()
    text += "# --- read from the OpenFAST model; not modelled by fowt (listed, not dropped):\n"
    text += "".join(f"#   - {x}\n" for x in model.not_modelled) or "#   (nothing)\n"
    text += "".join(f"# note: {x}\n" for x in model.notes)
    atomic_write(d / CASE_FILE, text)
    return model
