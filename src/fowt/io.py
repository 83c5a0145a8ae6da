"""Atomic file output shared by every writer: a temporary file in the target's folder, then ``os.replace``.

Readers never see half a file, and the file gets the permissions a plain ``open(path, "w")`` would give
(0o666 less the process umask), not the owner-only 0o600 of :func:`tempfile.mkstemp`.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable, Union

Content = Union[bytes, str, Callable[[str], object]]


def _default_mode() -> int:
    """0o666 & ~umask (the umask can only be read by setting it; it is put back at once)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def atomic_write(path, content: Content, *, encoding: str = "utf-8") -> Path:
    """Write ``content`` to ``path`` atomically and return the path.

    content: bytes, str (written with ``encoding``), or a callable ``write(tmp_path)`` that writes the file
    itself (``fig.savefig``, ``np.savez``, ``np.savetxt``, h5py). The temporary name ends with the target's own
    suffix, so writers that infer the format from it (matplotlib) or append one (numpy) see the right one.
    Parent folders are created; on any error the temporary file is removed and the target left untouched.
    """
    path = Path(path)
    data = None if callable(content) else (content.encode(encoding) if isinstance(content, str)
                                           else bytes(content))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=f".part{path.suffix}")
    try:
        if data is None:
            os.close(fd)
            content(tmp)
        else:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
        os.chmod(tmp, _default_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def output_directory(path, option: str = "-o") -> Path:
    """Create ``path`` (with parents) as an output directory and check it can be written; returns it.

    A path that cannot be a writable directory (under a regular file, on a read-only file system, without
    permission) is an :class:`~fowt.errors.InputError` naming the option, the path and the reason, raised
    before any work is done.
    """
    from fowt.errors import InputError

    p = Path(path)
    try:
        if p.exists() and not p.is_dir():
            raise NotADirectoryError(20, "exists and is not a directory", str(p))
        p.mkdir(parents=True, exist_ok=True)
        if not os.access(p, os.W_OK | os.X_OK):
            raise PermissionError(13, "Permission denied", str(p))
        # the last word: make and remove a file (os.access does not see read-only mounts for every user)
        fd, probe = tempfile.mkstemp(dir=p, prefix=".fowt-write-probe.")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise InputError(option, str(p), "a directory fowt can create and write",
                         hint=f"{exc.filename or p}: {exc.strerror or exc}") from None
    return p


def output_file(path, option: str = "-o") -> Path:
    """Check that the file ``path`` can be written (its folder is :func:`output_directory`); returns it."""
    from fowt.errors import InputError

    p = Path(path)
    if p.is_dir():
        raise InputError(option, str(p), "a file path (this is a directory)")
    try:
        output_directory(p.parent, option)
    except InputError as exc:
        raise InputError(option, str(p), "a file in a directory fowt can create and write",
                         hint=exc.hint) from None
    return p
