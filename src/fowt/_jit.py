"""fowt's numba policy and the helpers shared by the packages that compile kernels.

numba is a hard dependency (pyproject.toml). Every compiled kernel is made by :func:`kernel` (``numba.njit``
with the disk cache and no fast-math, so its results are reproducible and equal to the numpy reference to
round-off; the small scalar functions they share with numpy code, such as the rotation matrix, are made by
:func:`helper`), and one switch decides for the whole process whether the compiled kernels run: :data:`KERNELS`,
False when the environment sets ``FOWT_KERNELS=0``. Then every package takes its numpy reference path (the
flow solver, actuator line, blades, Morison loads, mooring, the per-step coupled loop instead of the fused
chunk), :func:`kernel` returns the plain Python function and numba is not imported by it. Paths with no numpy
formulation (``pressure='mg'``, ``backend='numba'`` blades) refuse to run with an InputError.
``FOWT_SOLVER_KERNELS=0`` (its older, solver-only name) is a deprecated alias of ``FOWT_KERNELS=0``.

numba's on-disk cache (``cache=True``) checks only the source file of the function it caches, not the modules
whose compiled functions it calls; a kernel composed from other modules' kernels would then load a stale
machine code after those changed. :func:`flush_cache_when_callees_change` keeps a hash of the callee modules'
sources next to the cache and flushes the cache when it differs.
"""

from __future__ import annotations

import contextlib
import os
import warnings


def _kernels_switch() -> bool:
    value = os.environ.get("FOWT_KERNELS")
    if value is None and "FOWT_SOLVER_KERNELS" in os.environ:
        warnings.warn("FOWT_SOLVER_KERNELS is deprecated: set FOWT_KERNELS (it switches every kernel, not only "
                      "the flow solver's)", DeprecationWarning, stacklevel=2)
        value = os.environ["FOWT_SOLVER_KERNELS"]
    return (value if value is not None else "1").strip() != "0"


#: run the compiled kernels (default); False with ``FOWT_KERNELS=0``: the numpy reference path everywhere.
#: Read it at call time (``_jit.KERNELS``), not by ``from fowt._jit import KERNELS``, so a test can switch it.
KERNELS: bool = _kernels_switch()


def kernel(fn=None, *, signature=None, **options):
    """The decorator of every fowt kernel: ``numba.njit(cache=True, fastmath=False, **options)``; with
    ``signature`` (a callable of ``numba.types`` returning the signature) an eagerly compiled, typed kernel.
    While :data:`KERNELS` is False (``FOWT_KERNELS=0``) it returns ``fn`` itself and numba is not imported."""

    def wrap(f):
        if not KERNELS:
            return f
        import numba

        opts = {"cache": True, "fastmath": False, **options}
        if signature is not None:
            return numba.njit(signature(numba.types), **opts)(f)
        return numba.njit(**opts)(f)

    return wrap(fn) if fn is not None else wrap


def helper(fn):
    """The decorator of a small scalar function that numpy code calls as plain Python and kernels call compiled
    into their own code (``numba.extending.register_jitable``; e.g. :func:`fowt.geometry.euler_rotation`).
    While :data:`KERNELS` is False it returns ``fn`` and numba is not imported. A helper is compiled into each
    cached kernel that calls it, so that kernel's module lists the helper's module in its
    :func:`flush_cache_when_callees_change` call."""
    if not KERNELS:
        return fn
    from numba.extending import register_jitable

    return register_jitable(fn)


def refuse_without_kernels(field: str, value, alternative: str) -> None:
    """InputError when :data:`KERNELS` is off and ``field = value`` names a path that has no numpy formulation."""
    if not KERNELS:
        from fowt.errors import InputError

        raise InputError(field, value, f"the compiled kernels (FOWT_KERNELS=0 turns them off), or {alternative}")


def flush_cache_when_callees_change(functions, modules, tag: str) -> None:
    """Flush the numba disk cache of each dispatcher in ``functions`` when the sources of ``modules`` changed
    since the last call (a ``<tag>.<name>.callees.sha256`` stamp in the cache directory), and recompile those
    already compiled (an eager signature loaded from the stale cache at import). Best effort: any I/O
    problem (read-only install, an unusual cache locator) leaves numba's own behaviour unchanged."""
    try:
        import hashlib
        from pathlib import Path

        h = hashlib.sha256()
        for mod in modules:
            h.update(Path(mod.__file__).read_bytes())
        digest = h.hexdigest()
        for fn in functions:
            stamp = Path(fn._cache.cache_path) / f"{tag}.{fn.__name__}.callees.sha256"
            if not stamp.exists() or stamp.read_text() != digest:
                fn._cache.flush()
                if fn.signatures:     # compiled eagerly (kernel(signature=...)), maybe from the stale cache
                    fn.recompile()
                stamp.write_text(digest)
    except Exception:  # pragma: no cover - read-only installs, unusual cache locators
        pass


# -- first-run compilation: say so, once, and keep it out of progress-bar ETAs ----------------------------------
#: numba compilations seen while :func:`announce_compiles` is active (top-level ones: a kernel and the kernels
#: it calls count once): count, seconds, nesting depth, start time, whether the notice was printed
_COMPILES = {"count": 0, "seconds": 0.0, "depth": 0, "t0": 0.0, "announced": False}

COMPILE_NOTICE = ("fowt: compiling the numba kernels (once after installing or updating fowt, about a minute; "
                  "later runs load them from numba's cache) ...")


def compile_count() -> int:
    """Number of numba compilations finished in this process while :func:`announce_compiles` was active."""
    return _COMPILES["count"]


@contextlib.contextmanager
def announce_compiles(write=None):
    """While active, the first numba compilation (a cache miss: numba fires ``numba:compile`` only when it
    does not load the kernel from its cache) prints :data:`COMPILE_NOTICE` once through ``write`` (default:
    ``tqdm.write`` to stderr, above any progress bar); on exit, if anything compiled, one line says how
    many kernels took how long. Progress bars call :func:`restart_eta_after_compile`."""
    import sys
    import time

    from numba.core import event

    if write is None:
        def write(msg):
            from tqdm import tqdm
            tqdm.write(msg, file=sys.stderr)

    c = _COMPILES

    class _Listener(event.Listener):
        def on_start(self, ev):
            c["depth"] += 1
            if c["depth"] == 1:
                c["t0"] = time.perf_counter()
                if not c["announced"]:
                    c["announced"] = True
                    write(COMPILE_NOTICE)

        def on_end(self, ev):
            c["depth"] = max(0, c["depth"] - 1)
            if c["depth"] == 0:
                c["count"] += 1
                c["seconds"] += time.perf_counter() - c["t0"]

    n0, s0 = c["count"], c["seconds"]
    try:
        with event.install_listener("numba:compile", _Listener()):
            yield
    finally:
        if c["count"] > n0:
            n = c["count"] - n0
            write(f"fowt: compiled {n} numba kernel{'s' if n > 1 else ''} in {c['seconds'] - s0:.0f} s (cached "
                  "for later runs)")


def restart_eta_after_compile(bar, seen: int, pending: int = 0) -> int:
    """Call before ``bar.update(pending)``: when numba compiled since ``seen`` (a :func:`compile_count`),
    restart the bar's rate estimate from now, the ``pending`` steps (done while compiling) left out of it, so
    its ETA counts steps, not the one-off compilation (tqdm's smoothed rate would otherwise carry the compile
    time for many updates). Returns the new count to pass next time."""
    now = compile_count()
    if now == seen or bar is None:
        return now
    from tqdm.std import EMA

    bar.last_print_t = bar._time()      # noqa: SLF001 - tqdm's own clock
    bar._ema_dn, bar._ema_dt = EMA(bar.smoothing), EMA(bar.smoothing)   # noqa: SLF001
    bar._ema_miniters = EMA(bar.smoothing)                              # noqa: SLF001
    bar.last_print_n = bar.n + pending
    return now
