"""Helpers for fowt's numba kernels, shared by the packages that compile them.

numba's on-disk cache (``cache=True``) checks only the source file of the function it caches, not the modules
whose compiled functions it calls; a kernel composed from other modules' kernels would then load a stale
machine code after those changed. :func:`flush_cache_when_callees_change` keeps a hash of the callee modules'
sources next to the cache and flushes the cache when it differs.
"""

from __future__ import annotations


def flush_cache_when_callees_change(functions, modules, tag: str) -> None:
    """Flush the numba disk cache of each dispatcher in ``functions`` when the sources of ``modules`` changed
    since the last call (a ``<tag>.<name>.callees.sha256`` stamp in the cache directory). Best effort: any I/O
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
                stamp.write_text(digest)
    except Exception:  # pragma: no cover - read-only installs, unusual cache locators
        pass
