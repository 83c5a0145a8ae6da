"""One run of a case directory (``fowt run``): the output directory claimed, the case it ran written beside the
results, the simulation built and run (:func:`fowt.coupling.loop.run_simulation`), the LES outputs, a summary.

:func:`prepare_run` does everything that can refuse before any work (an output directory that cannot be written,
one that holds a run or another case's ``case.yaml``, ``restart`` with ``overwrite``); :meth:`CaseRun.execute`
builds and runs the simulation. Without a case, the default case (:func:`fowt.coupling.les.default_les_case`)
runs in ``output`` or ``./fowt-default/`` and is written there.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: :attr:`CaseRun._before` until :meth:`CaseRun.execute` has built the simulation
_NOT_STARTED = object()


@dataclass
class CaseRun:
    """A prepared run: the case, where it runs and what it may write."""

    case: Any                  # fowt.cases.case.Case, as run (``model`` applied)
    case_arg: str              # the case as named (the default case: its run directory)
    out_dir: Path
    writes_case: bool          # the run directory is not the case's: it gets the case it ran as case.yaml
    duration: float | None
    restart: bool
    _before: Any = _NOT_STARTED

    @property
    def checkpoint(self) -> Path:
        return self.out_dir / "checkpoint.h5"

    def _stamp(self):
        # checkpoints are written atomically (a new file each time): inode and mtime tell a new one
        st = self.checkpoint.stat() if self.checkpoint.exists() else None
        return None if st is None else (st.st_ino, st.st_mtime_ns)

    def checkpoint_written(self) -> bool:
        """Whether :meth:`execute` wrote a checkpoint (after a Ctrl-C or a guard stop: the state to resume)."""
        return self._before is not _NOT_STARTED and self.checkpoint.exists() and self._stamp() != self._before

    def execute(self, progress: bool = True) -> dict:
        """Build and run the simulation; the summary (paths, simulated and wall time, mean power, slots)."""
        import numpy as np

        from fowt.coupling.components import build_simulation
        from fowt.coupling.loop import run_simulation
        from fowt.coupling.output import read_run

        case = self.case
        sim = build_simulation(case)
        self._before = self._stamp()
        t0 = time.perf_counter()
        path = run_simulation(sim, self.out_dir / "run.h5", checkpoint=self.checkpoint, duration=self.duration,
                              restart=self.restart, progress=progress)
        wall = time.perf_counter() - t0
        les_out = None
        if case.model == "les":
            from fowt.coupling.les import write_les_outputs

            les_out = write_les_outputs(sim, self.out_dir, path)
        r = read_run(path)
        return {"output": str(path), "checkpoint": str(self.checkpoint), "case": case.name,
                "model": case.model, "simulated_s": float(r.time[-1] + case.dt), "wall_s": wall,
                "mean_gen_power_W": float(np.mean(r["gen_power_W"])),
                "slots": {"platform": sim.platform is not None, "blades": sim.blades is not None,
                          "controllers": sim.control is not None},
                "les": les_out}


def prepare_run(case: str | None, output: str | None = None, *, model: str | None = None,
                duration: float | None = None, restart: bool = False, overwrite: bool = False) -> CaseRun:
    """The run of case directory or file ``case`` (None: the default case) into ``output`` (None: the case's
    directory), refused before any work when it would replace a result silently."""
    from fowt.cases.case import CASE_FILE, load_case
    from fowt.errors import InputError
    from fowt.io import output_directory

    if overwrite and restart:
        raise InputError("--overwrite", "with --restart", "one of them: --restart continues the run in place, "
                         "--overwrite replaces it")
    default = None
    if case is None:   # the default case, run in (and written into) -o or ./fowt-default/
        from fowt.coupling.les import default_les_case

        case = str(Path(output) if output else Path("fowt-default"))
        if not (Path(case) / CASE_FILE).exists():
            default = default_les_case()
    loaded = default if default is not None else load_case(case)
    case_dir = Path(case) if Path(case).is_dir() or default is not None else Path(case).parent
    out_dir = Path(output) if output else case_dir
    output_directory(out_dir)   # a path that cannot be written: an error before any work
    if model:
        loaded = loaded.replace(model=model)
    # the case as run, for the run directory (which always holds the case it ran) when that is not the case's
    ran = loaded
    if duration is not None and round(duration / loaded.dt) >= 1:   # as the loop rounds it to steps
        ran = loaded.replace(duration=round(duration / loaded.dt) * loaded.dt)
    ran = _portable(ran, case_dir)
    writes_case = default is not None or out_dir.resolve() != case_dir.resolve()
    if not restart:
        _claim(out_dir, ran, check_other=writes_case and default is None, overwrite=overwrite)
    out_dir.mkdir(parents=True, exist_ok=True)
    if writes_case:
        ran.write(out_dir)
    return CaseRun(case=loaded, case_arg=case, out_dir=out_dir, writes_case=writes_case, duration=duration,
                   restart=restart)


def _claim(out_dir: Path, ran, *, check_other: bool, overwrite: bool) -> None:
    """Never replace a result silently: the run files, or (``check_other``) another case's case.yaml in the
    output directory; ``overwrite`` removes the run files."""
    from fowt.cases.case import CASE_FILE, load_case
    from fowt.coupling.output import RUN_FILES, existing_run
    from fowt.errors import FowtError, ResultExistsError

    held = existing_run(out_dir)
    other = None
    if check_other and (out_dir / CASE_FILE).exists():
        try:
            if load_case(out_dir).to_dict() != ran.to_dict():
                other = f"{CASE_FILE} of another case"
        except FowtError:
            other = f"a {CASE_FILE} fowt cannot read"
    if (held or other) and not overwrite:
        raise ResultExistsError(f"{out_dir} already holds {'a run: ' + held if held else other}"
                                f"{'; and ' + other if held and other else ''}; --overwrite replaces it"
                                + (", --restart continues it" if held else ""))
    if overwrite:
        for name in RUN_FILES:
            (out_dir / name).unlink(missing_ok=True)


def _portable(case, case_dir: Path):
    """The case with relative paths (``turbine:``, ``control.discon_library``, ``control.discon_infile``) made
    absolute (from the case directory), so that its copy in another run directory names the same files."""
    from fowt.cases.presets import TURBINES

    def absolute(name: str) -> str:
        p = case_dir / name
        return str(p.resolve()) if name and not Path(name).is_absolute() and p.exists() else name

    c = case.control   # the DISCON library and its input file are paths from the case directory too
    control = dataclasses.replace(c, discon_library=absolute(c.discon_library),
                                  discon_infile=absolute(c.discon_infile))
    if control != c:
        case = case.replace(control=control)
    if case.turbine in TURBINES:
        return case
    return case.replace(turbine=absolute(case.turbine))
