"""Checkpoints: the union of every component's ``state()`` in one HDF5 file, written atomically.

Layout: one group per component (``flow``, ``platform``, ``blades``, ``controller``, ``loop`` ...), each holding
that component's state dict; nested dicts become sub-groups, strings become string datasets. Values are stored
with their dtype, so reading a checkpoint back gives the very same bits and a restarted run continues exactly as
the continuous run would have. Writing goes to a temporary file moved into place with ``os.replace``, so an
interrupted write never leaves a broken checkpoint behind.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from fowt import __version__
from fowt.errors import InputError

FORMAT = "fowt-checkpoint-1"


def _write_group(group, state: Mapping[str, Any], where: str) -> None:
    import h5py

    for key, value in state.items():
        if isinstance(value, Mapping):
            _write_group(group.create_group(key), value, f"{where}/{key}")
        elif isinstance(value, str):
            group.create_dataset(key, data=value, dtype=h5py.string_dtype())
        else:
            arr = np.asarray(value)
            if arr.dtype == object:
                raise TypeError(f"checkpoint: state '{where}/{key}' is not a plain array ({type(value).__name__})")
            group.create_dataset(key, data=arr)


def _read_group(group) -> dict[str, Any]:
    import h5py

    out: dict[str, Any] = {}
    for key, item in group.items():
        if isinstance(item, h5py.Group):
            out[key] = _read_group(item)
        elif h5py.check_string_dtype(item.dtype) is not None:
            v = item[()]
            out[key] = v.decode() if isinstance(v, bytes) else str(v)
        else:
            v = item[()]
            out[key] = v if isinstance(v, np.ndarray) else np.asarray(v, dtype=item.dtype)
    return out


def write_checkpoint(path: str | os.PathLike, states: Mapping[str, Mapping[str, Any]],
                     attrs: Mapping[str, Any] | None = None) -> Path:
    """Write ``states`` (component name -> state dict) atomically to ``path``."""
    import h5py

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    from fowt.io import atomic_write

    def write(tmp):
        with h5py.File(tmp, "w") as h5:
            h5.attrs["format"] = FORMAT
            h5.attrs["fowt_version"] = __version__
            for k, v in (attrs or {}).items():
                h5.attrs[k] = v
            for name, state in states.items():
                _write_group(h5.create_group(name), state, name)

    atomic_write(p, write)
    return p


def read_checkpoint(path: str | os.PathLike) -> tuple[dict[str, dict[str, Any]], dict[str, Any]]:
    """Read a checkpoint: (component name -> state dict, file attributes)."""
    import h5py

    p = Path(path)
    if not p.is_file():
        raise InputError("checkpoint", str(p), "a checkpoint written by 'fowt run' (run without --restart first)")
    try:
        with h5py.File(p, "r") as h5:
            if h5.attrs.get("format") != FORMAT:
                raise InputError("checkpoint", str(p), f"a {FORMAT} file")
            attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in h5.attrs.items()}
            states = {name: _read_group(g) for name, g in h5.items()}
    except (OSError, KeyError) as exc:  # truncated or damaged: h5py raises OSError (or KeyError inside a group)
        raise InputError("checkpoint", str(p), "a complete, readable checkpoint HDF5 file (is it truncated?)",
                         hint=str(exc)[:160]) from None
    return states, attrs
