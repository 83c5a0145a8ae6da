"""Shared fixtures of the controller tests."""

import importlib.util
import os
from pathlib import Path

import pytest


@pytest.fixture
def rosco_libdiscon() -> Path:
    """ROSCO's compiled controller: $FOWT_ROSCO_LIBDISCON, or lib/libdiscon.so of an installed rosco wheel
    (.ci/setup.d/rosco.sh installs it); the test is skipped, saying so, when there is none."""
    env = os.environ.get("FOWT_ROSCO_LIBDISCON")
    if env:
        return Path(env)
    spec = importlib.util.find_spec("rosco")
    lib = None
    if spec is not None and spec.submodule_search_locations:
        lib = Path(list(spec.submodule_search_locations)[0]) / "lib" / "libdiscon.so"
    if lib is None or not lib.is_file():
        pytest.skip("no ROSCO libdiscon.so (install the rosco wheel, .ci/setup.d/rosco.sh, or set "
                    "FOWT_ROSCO_LIBDISCON)")
    return lib
