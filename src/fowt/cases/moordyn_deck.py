"""MoorDyn input files: write one from a fowt mooring definition, read a user's into one.

:func:`write_moordyn_input` writes a MoorDyn v2 input file (sections LINE TYPES, POINTS, LINES, OPTIONS; Hall
2023, MoorDyn v2 documentation, "Input File"): one line type per distinct :class:`MooringLineType`, a ``Fixed``
point per anchor (earth frame) and a ``Coupled`` point per fairlead (its earth position at the reference pose,
which is the body-frame position since the platform reference point is the earth origin when undisplaced), one
line per fowt line from its anchor (end A) to its fairlead (end B). The fairleads are coupled points (three DoF
each, as MoorDyn v1's "Vessel" points), so fowt itself turns the platform's 6-DoF pose and velocity into
fairlead kinematics and the point forces into the 6-DoF load: no Euler-angle convention is shared with MoorDyn.

:func:`read_moordyn_input` reads MoorDyn v2 files and v1 files (LINE DICTIONARY, NODE PROPERTIES or CONNECTION
PROPERTIES, LINE PROPERTIES), fairleads given as ``Coupled``/``Vessel`` points or as points on a coupled body
(``Body1``, ``Turbine1``; body-relative coordinates plus the body's reference position). fowt's definition holds
single-segment lines from an anchor to a fairlead; a deck with free connection points, clump weights or rods
is refused with the line named.

What a fowt line type has no field for is written as MoorDyn's usual values and ignored on reading: internal
damping ``BA/-zeta`` (written as a damping ratio, default -0.8 = 80 % of critical of each segment's axial mode),
bending stiffness EI = 0, added-mass coefficients Ca = 1, CaAx = 0. The seabed friction coefficient CB of the
lines goes to MoorDyn's kinetic friction options ``mu_kT`` / ``mu_kA`` (one value for the whole system in
MoorDyn: the lines' largest).
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np

from fowt.cases.platform import MooringLineType, MooringSystemDefinition
from fowt.errors import InputError

#: MoorDyn options written by default (OC3 r-test MoorDyn deck values where it has them)
DEFAULT_OPTIONS = {
    "kbot": 3.0e6,        # seabed contact stiffness (Pa/m)
    "cbot": 3.0e5,        # seabed contact damping (Pa s/m)
    "TmaxIC": 120.0,      # max time of the dynamic-relaxation initial condition (s)
    "CdScaleIC": 4.0,     # drag scaling during the initial condition
    "threshIC": 0.001,    # convergence threshold of the initial condition (relative fairlead tension change)
}


def _fmt(x: float) -> str:
    return repr(float(x))   # shortest round-tripping decimal: the reader gets the same double back


def write_moordyn_input(defn: MooringSystemDefinition, path, *, dt: float = 0.002, n_segments: int = 20,
                        damping_ratio: float = 0.8, ca: float = 1.0, ca_axial: float = 0.0,
                        options: dict | None = None, title: str = "written by fowt") -> Path:
    """Write ``defn`` as a MoorDyn v2 input file at ``path`` (atomically); returns the path.

    ``dt``: MoorDyn's internal time step dtM (s); ``n_segments``: segments per line; ``damping_ratio``: internal
    axial damping as a fraction of critical (MoorDyn's negative BA convention); ``ca`` / ``ca_axial``: added-mass
    coefficients; ``options``: extra or overriding MoorDyn options (name -> value).
    """
    if not isinstance(defn, MooringSystemDefinition):
        raise InputError("mooring", type(defn).__name__, "a MooringSystemDefinition")
    if not (math.isfinite(dt) and dt > 0):
        raise InputError("mooring.dt_s", dt, "a MoorDyn time step > 0 (s)")
    if int(n_segments) != n_segments or n_segments < 1:
        raise InputError("mooring.segments", n_segments, "an integer >= 1")
    if not (math.isfinite(damping_ratio) and damping_ratio > 0):
        raise InputError("mooring.damping_ratio", damping_ratio, "> 0 (fraction of critical)")
    path = Path(path)
    def key(ln):   # a MoorDyn line type: the section properties, not the length
        return (ln.diameter, ln.mass_per_length, ln.ea, ln.cd_normal, ln.cd_tangential)

    types: list[MooringLineType] = []
    for ln in defn.lines:
        if key(ln) not in [key(t) for t in types]:
            types.append(ln)
    names = [f"type{[key(t) for t in types].index(key(ln)) + 1}" for ln in defn.lines]
    n = defn.n_lines
    out = ["--------------------- MoorDyn Input File ------------------------------------",
           f"fowt mooring ({title})",
           "----------------------- LINE TYPES ------------------------------------------",
           "TypeName  Diam  Mass/m  EA  BA/-zeta  EI  Cd  Ca  CdAx  CaAx",
           "(name)  (m)  (kg/m)  (N)  (N-s/-)  (N-m^2)  (-)  (-)  (-)  (-)"]
    for k, ln in enumerate(types):
        out.append(f"type{k + 1}  {_fmt(ln.diameter)}  {_fmt(ln.mass_per_length)}  {_fmt(ln.ea)}  "
                   f"{_fmt(-damping_ratio)}  0.0  {_fmt(ln.cd_normal)}  {_fmt(ca)}  {_fmt(ln.cd_tangential)}  "
                   f"{_fmt(ca_axial)}")
    out += ["---------------------- POINTS --------------------------------",
            "ID  Attachment  X  Y  Z  Mass  Volume  CdA  CA",
            "(#)  (-)  (m)  (m)  (m)  (kg)  (m^3)  (m^2)  (-)"]
    for i in range(n):
        a = defn.anchors[i]
        out.append(f"{i + 1}  Fixed  {_fmt(a[0])}  {_fmt(a[1])}  {_fmt(a[2])}  0  0  0  0")
    for i in range(n):
        f = defn.fairleads[i]
        out.append(f"{n + i + 1}  Coupled  {_fmt(f[0])}  {_fmt(f[1])}  {_fmt(f[2])}  0  0  0  0")
    out += ["---------------------- LINES --------------------------------------",
            "ID  LineType  AttachA  AttachB  UnstrLen  NumSegs  Outputs",
            "(#)  (name)  (#)  (#)  (m)  (-)  (-)"]
    for i, ln in enumerate(defn.lines):
        out.append(f"{i + 1}  {names[i]}  {i + 1}  {n + i + 1}  {_fmt(ln.length)}  {int(n_segments)}  -")
    opts = {"dtM": float(dt), "WtrDpth": defn.water_depth, "WtrDnsty": defn.rho, "g": defn.g}
    opts.update(DEFAULT_OPTIONS)
    mu = max(ln.seabed_friction for ln in defn.lines)
    if mu > 0:
        opts.update(FrictionCoefficient=mu)
    opts.update(options or {})
    out.append("---------------------- OPTIONS -----------------------------------------")
    for k, val in opts.items():
        out.append(f"{_fmt(val) if isinstance(val, float) else val}  {k}")
    out.append("------------------------- need this line -------------------------------------")
    text = "\n".join(out) + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
    return path


# -- reading --------------------------------------------------------------------------------------------------
_FIXED = {"fixed", "fix", "anchor"}
_COUPLED = {"coupled", "vessel", "vessel1", "cpld", "fairlead"}
_FREE = {"free", "connect", "con", "point"}


def _sections(lines: list[str]):
    """(section name, [(line number, tokens)]) for each '---' delimited section."""
    cur, rows, out = None, [], []
    for no, raw in enumerate(lines, start=1):
        s = raw.strip()
        if s.startswith("---"):
            if cur is not None:
                out.append((cur, rows))
            cur, rows = s.strip("- ").upper(), []
            continue
        if cur is None or not s or s.startswith("#"):
            continue
        rows.append((no, s.split()))
    if cur is not None:
        out.append((cur, rows))
    return out


def _num(tok: str, file, field: str, no: int, depth: float | None = None) -> float:
    t = tok.lower()
    if depth is not None and t in ("depth", "-depth"):
        return -depth
    try:
        x = float(tok)
    except ValueError:
        raise InputError(field, tok, "a number", file=file, hint=f"line {no}") from None
    if not math.isfinite(x):
        raise InputError(field, tok, "a finite number", file=file, hint=f"line {no}")
    return x


def _table(rows):
    """Data rows of a table: the header row of names and the row of units dropped (rows whose first token is
    not a number or a name used as data are headers: the first two rows of every MoorDyn table)."""
    return rows[2:] if len(rows) >= 2 else []


def _read_sections(path: Path) -> tuple[dict[str, list], bool]:
    """The rows of each MoorDyn section by kind (types, points, lines, bodies, rods, options) and whether the
    deck is v1; an InputError for a missing file or a missing LINE TYPES / POINTS / LINES section."""
    file = str(path)
    if not path.is_file():
        raise InputError("mooring.moordyn_file", file, "an existing MoorDyn input file", file=file)
    try:
        text = path.read_text(errors="replace").splitlines()
    except OSError as exc:
        raise InputError("mooring.moordyn_file", file, f"a readable file ({exc.strerror})", file=file) from None
    secs = _sections(text)
    by_kind: dict[str, list] = {}
    for name, rows in secs:
        if "LINE TYPE" in name or "LINE DICTIONARY" in name:
            by_kind["types"] = rows
        elif "POINT" in name or "NODE" in name or "CONNECTION" in name:
            by_kind["points"] = rows
        elif "LINE PROPERTIES" in name or name.startswith("LINES"):
            by_kind["lines"] = rows
        elif "BOD" in name:
            by_kind["bodies"] = rows
        elif "ROD" in name:
            by_kind.setdefault("rods", []).extend(_table(rows))
        elif "OPTION" in name:
            by_kind["options"] = rows
    v1 = any("LINE DICTIONARY" in n or "LINE PROPERTIES" in n for n, _ in secs)
    for need in ("types", "points", "lines"):
        if need not in by_kind:
            label = {"types": "LINE TYPES", "points": "POINTS", "lines": "LINES"}[need]
            raise InputError(f"{label} section", "missing", f"a MoorDyn input with a {label} section", file=file)
    return by_kind, v1


def _read_options(rows, file: str) -> tuple[float | None, float, float, float]:
    """Water depth (None when not given), water density, gravity and seabed friction from the OPTIONS rows
    ("value name", v1 and v2)."""
    opts: dict[str, tuple[str, int]] = {}
    for no, tok in rows:
        if len(tok) >= 2:
            opts[tok[1]] = (tok[0], no)

    def opt(names, default):
        for nm in names:
            for key, (val, no) in opts.items():
                if key.lower() == nm.lower():
                    return _num(val, file, f"OPTIONS {key}", no)
        return default
    depth = opt(("WtrDpth", "depth", "WaterDepth"), None)
    rho = opt(("WtrDnsty", "rhoW", "rho"), 1025.0)
    g = opt(("g", "gravity"), 9.80665)
    mu = opt(("FrictionCoefficient", "mu_kT", "mu_kA"), 0.0)
    return depth, rho, g, mu


def _read_line_types(rows, v1: bool, mu: float, file: str) -> dict[str, MooringLineType]:
    """The LINE TYPES (v2) or LINE DICTIONARY (v1) rows as line types (unit length) by lower-case name."""
    types: dict[str, MooringLineType] = {}
    for no, tok in _table(rows):
        if len(tok) < 4:
            raise InputError("LINE TYPES", " ".join(tok), "name, diameter, mass per length, EA, ...", file=file,
                             hint=f"line {no}")
        name = tok[0]
        d = _num(tok[1], file, f"LINE TYPES {name} Diam", no)
        m = _num(tok[2], file, f"LINE TYPES {name} Mass/m", no)
        ea_tok = tok[3].split("|")[0]   # v2 non-linear EA tables (file names) are not modelled
        try:
            ea = float(ea_tok)
        except ValueError:
            raise InputError(f"LINE TYPES {name} EA", tok[3], "a constant axial stiffness (N); non-linear EA "
                             "curves are not modelled by fowt", file=file, hint=f"line {no}") from None
        # v1: Name Diam MassDen EA BA/-zeta Can Cat Cdn Cdt;  v2: Name Diam Mass EA BA EI Cd Ca CdAx CaAx
        if v1:
            cdn = _num(tok[7], file, f"LINE TYPES {name} Cdn", no) if len(tok) > 7 else 1.6
            cdt = _num(tok[8], file, f"LINE TYPES {name} Cdt", no) if len(tok) > 8 else 0.1
        else:
            cdn = _num(tok[6], file, f"LINE TYPES {name} Cd", no) if len(tok) > 6 else 1.6
            cdt = _num(tok[8], file, f"LINE TYPES {name} CdAx", no) if len(tok) > 8 else 0.1
        try:
            types[name.lower()] = MooringLineType(length=1.0, diameter=d, mass_per_length=m, ea=ea,
                                                  seabed_friction=max(mu, 0.0), cd_normal=max(cdn, 0.0),
                                                  cd_tangential=max(cdt, 0.0))
        except InputError as exc:
            raise InputError(f"LINE TYPES {name} ({exc.field})", exc.value, exc.expected, file=file,
                             hint=f"line {no}") from None
    return types


def _read_bodies(rows, file: str) -> dict[str, np.ndarray]:
    """Reference positions of the coupled bodies by ID (points "BodyN" are relative to them)."""
    bodies: dict[str, np.ndarray] = {}
    for no, tok in _table(rows):
        if len(tok) < 8:
            continue
        bid = tok[0]
        r6 = [_num(x, file, f"BODIES {bid} position", no) for x in tok[2:8]]
        if any(abs(a) > 0 for a in r6[3:]):
            raise InputError(f"BODIES {bid} orientation", r6[3:], "a body at zero rotation in its reference "
                             "position (fowt's fairleads are body-frame points of the unrotated platform)",
                             file=file, hint=f"line {no}")
        if tok[1].lower() not in _COUPLED:
            raise InputError(f"BODIES {bid} attachment", tok[1], "a Coupled body (the platform)", file=file,
                             hint=f"line {no}")
        bodies[bid] = np.array(r6[:3])
    return bodies


def _read_points(rows, bodies: dict, depth: float | None, file: str) -> dict[str, tuple[str, np.ndarray, int]]:
    """The points (ID Attachment X Y Z ...) by ID: (anchor / fairlead / free, earth position, file line)."""
    points: dict[str, tuple[str, np.ndarray, int]] = {}
    for no, tok in _table(rows):
        if len(tok) < 5:
            raise InputError("POINTS", " ".join(tok), "ID, attachment, X, Y, Z, ...", file=file, hint=f"line {no}")
        pid, att = tok[0], tok[1].lower()
        xyz = np.array([_num(tok[2 + k], file, f"POINTS {pid} {'XYZ'[k]}", no, depth) for k in range(3)])
        if att in _FIXED:
            kind = "anchor"
        elif att in _COUPLED:
            kind = "fairlead"
        elif att.startswith(("body", "turbine")):
            num = re.sub(r"^(body|turbine)", "", att) or "1"
            if num not in bodies and att.startswith("body"):
                raise InputError(f"POINTS {pid} attachment", tok[1], f"a body listed in BODIES "
                                 f"(listed: {sorted(bodies) or 'none'})", file=file, hint=f"line {no}")
            xyz = xyz + bodies.get(num, np.zeros(3))
            kind = "fairlead"
        elif att in _FREE:
            kind = "free"
        else:
            raise InputError(f"POINTS {pid} attachment", tok[1], "Fixed, Coupled/Vessel, BodyN or Free",
                             file=file, hint=f"line {no}")
        points[pid] = (kind, xyz, no)
    return points


def _read_lines(rows, v1: bool, types: dict, points: dict, file: str) -> tuple[list, list, list]:
    """The lines (v1 LINE PROPERTIES or v2 LINES rows), each from an anchor to a fairlead: (line types with
    their lengths, fairlead positions, anchor positions)."""
    lines, fairleads, anchors = [], [], []
    for no, tok in _table(rows):
        if v1:   # Line LineType UnstrLen NumSegs NodeAnch NodeFair Flags
            if len(tok) < 6:
                raise InputError("LINE PROPERTIES", " ".join(tok), "ID, type, length, segments, anchor node, "
                                 "fairlead node", file=file, hint=f"line {no}")
            lid, ltype, length_tok, ends = tok[0], tok[1], tok[2], (tok[4], tok[5])
        else:    # ID LineType AttachA AttachB UnstrLen NumSegs Outputs
            if len(tok) < 6:
                raise InputError("LINES", " ".join(tok), "ID, type, attach A, attach B, length, segments",
                                 file=file, hint=f"line {no}")
            lid, ltype, length_tok, ends = tok[0], tok[1], tok[4], (tok[2], tok[3])
        where = f"line {no}, MoorDyn line {lid}"
        lt = types.get(ltype.lower())
        if lt is None:
            raise InputError(f"LINES {lid} LineType", ltype, f"a type listed in LINE TYPES "
                             f"(listed: {', '.join(sorted(types)) or 'none'})", file=file, hint=where)
        length = _num(length_tok, file, f"LINES {lid} UnstrLen", no)
        kinds = []
        for e in ends:
            if e not in points:
                raise InputError(f"LINES {lid} attachment", e, f"a point ID listed in POINTS "
                                 f"(rods and free lines are not modelled by fowt)", file=file, hint=where)
            kinds.append(points[e][0])
        if sorted(kinds) != ["anchor", "fairlead"]:
            raise InputError(f"LINES {lid} attachments", f"{ends[0]} ({kinds[0]}) - {ends[1]} ({kinds[1]})",
                             "one Fixed anchor and one Coupled fairlead (fowt's lines run from an anchor to a "
                             "fairlead without free connection points)", file=file, hint=where)
        ia = kinds.index("anchor")
        a, fl = points[ends[ia]][1], points[ends[1 - ia]][1]
        if a[2] >= fl[2]:
            raise InputError(f"LINES {lid} anchor z", f"{a[2]:.3f} m",
                             f"an anchor below its fairlead (fairlead z = {fl[2]:.3f} m)", file=file, hint=where)
        if length <= 0:
            raise InputError(f"LINES {lid} UnstrLen", length, "> 0 (m)", file=file, hint=where)
        lines.append(MooringLineType(length=length, diameter=lt.diameter, mass_per_length=lt.mass_per_length,
                                     ea=lt.ea, seabed_friction=lt.seabed_friction, cd_normal=lt.cd_normal,
                                     cd_tangential=lt.cd_tangential))
        anchors.append(a)
        fairleads.append(fl)
    if not lines:
        raise InputError("LINES", "no lines", "at least one line", file=file)
    return lines, fairleads, anchors


def read_moordyn_input(path) -> MooringSystemDefinition:
    """Read a MoorDyn (v1 or v2) input file into a :class:`MooringSystemDefinition` (see the module docstring).

    Bad input raises :class:`InputError` naming the file, the line (file line number and MoorDyn line ID) and
    the value: a missing file, an unknown line type or point, a line anchored above its fairlead, a line that is
    not anchor-to-fairlead."""
    path = Path(path)
    file = str(path)
    by_kind, v1 = _read_sections(path)
    depth, rho, g, mu = _read_options(by_kind.get("options", []), file)
    types = _read_line_types(by_kind["types"], v1, mu, file)
    bodies = _read_bodies(by_kind.get("bodies", []), file)
    points = _read_points(by_kind["points"], bodies, depth, file)
    lines, fairleads, anchors = _read_lines(by_kind["lines"], v1, types, points, file)
    if depth is None:   # v1/v2 without WtrDpth: the deepest anchor is on the seabed
        depth = -min(a[2] for a in anchors)
    try:
        return MooringSystemDefinition(lines=tuple(lines), fairleads=np.array(fairleads),
                                       anchors=np.array(anchors), water_depth=float(depth), rho=float(rho),
                                       g=float(g))
    except InputError as exc:
        raise InputError(exc.field, exc.value, exc.expected, file=file, hint=exc.hint) from None


__all__ = ["write_moordyn_input", "read_moordyn_input", "DEFAULT_OPTIONS"]
