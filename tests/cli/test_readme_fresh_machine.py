"""The README's two commands work exactly as written on a machine that has only Python: a fresh clone of this
repository, a fresh virtual environment without system site packages, PyPI as the only source.

The commands are read from the first ``bash`` block of README.md (so the test follows the README), run with
bash in the clone with the venv first on PATH. The inner ``python3 -m pytest -q`` is the whole suite again;
``FOWT_README_TEST_INNER`` (set here for the inner commands) makes this test skip itself there, so it never
recurses. CI cost: the pip install (a few minutes, less with pip's cache), the default LES run with its first
numba compile (~2-3 min) and the suite (~9 min) once more, well inside CI's 90 minutes.

Local check without the inner suite: ``FOWT_README_INNER_PYTEST_ADDOPTS="-k help"`` is passed to the inner
pytest as PYTEST_ADDOPTS (CI leaves it unset, so CI runs the README's command exactly).
"""

import os
import re
import shutil
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
INNER = "FOWT_README_TEST_INNER"


def readme_commands(readme: Path = ROOT / "README.md") -> list[str]:
    """The command lines of the first ```bash block of the README."""
    m = re.search(r"```bash\n(.*?)```", readme.read_text(), re.S)
    assert m, "README.md has no ```bash block"
    return [line.strip() for line in m.group(1).splitlines() if line.strip() and not line.startswith("#")]


def test_readme_commands_are_the_install_run_and_test_commands():
    """Fast half: the README's first command installs what the second needs (pytest comes with the install),
    and .ci/run runs exactly the README's test command."""
    import tomllib

    install, test = readme_commands()
    assert install.startswith("pip install ") and "fowt run -o fowt-default" in install
    extra = re.search(r'pip install "?\.\[([\w,]+)\]"?', install)
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    deps = project["dependencies"] + sum((project["optional-dependencies"][e] for e in
                                          (extra.group(1).split(",") if extra else [])), [])
    assert any(re.match(r"pytest\b", d) for d in deps), f"'{install}' does not install pytest"
    assert test == "python3 -m pytest -q"
    ci = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()
          if line.strip() and not line.lstrip().startswith("#")]
    assert ci[-1] == test, f".ci/run ends with '{ci[-1]}', the README's test command is '{test}'"


def _pypi_reachable() -> bool:
    try:
        with urllib.request.urlopen("https://pypi.org/simple/pip/", timeout=15) as r:
            return r.status == 200
    except OSError:
        return False


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get(INNER) == "1", reason="inside the README test's own inner pytest run")
def test_readme_commands_on_a_fresh_clone_and_venv(tmp_path):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("needs git and this source tree as a git repository")
    if not _pypi_reachable():
        pytest.skip("PyPI is not reachable: a fresh venv cannot install the dependencies")
    clone, venv = tmp_path / "fowt", tmp_path / "venv"
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)   # no system site packages
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "PYTEST_ADDOPTS", "PYTHONSTARTUP",
                        "MPLBACKEND", "PYVISTA_OFF_SCREEN", "DISPLAY", "WAYLAND_DISPLAY")}   # a headless box
    env.update(PATH=f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}", VIRTUAL_ENV=str(venv), **{INNER: "1"})
    if os.environ.get("FOWT_README_INNER_PYTEST_ADDOPTS"):
        env["PYTEST_ADDOPTS"] = os.environ["FOWT_README_INNER_PYTEST_ADDOPTS"]
    install_and_run, test = readme_commands()
    log = tmp_path / "readme.log"
    for command in (install_and_run, test):
        with log.open("a") as fh:
            fh.write(f"$ {command}\n")
            fh.flush()
            proc = subprocess.run(["bash", "-c", command], cwd=clone, env=env, stdout=fh,
                                  stderr=subprocess.STDOUT, timeout=3600)
        tail = "\n".join(log.read_text().splitlines()[-40:])
        assert proc.returncode == 0, f"'{command}' exited {proc.returncode}:\n{tail}"
    # the install brought the package and pytest into the venv, not from the system
    probe = subprocess.run([str(venv / "bin" / "python3"), "-c",
                            "import fowt, pytest, sys; print(fowt.__file__); print(sys.prefix)"],
                           env=env, capture_output=True, text=True, check=True).stdout.split()
    assert probe[0].startswith(str(venv)) and probe[1] == str(venv)
    # the default run wrote what the README says it writes, into fowt-default/
    out = clone / "fowt-default"
    for name in ("run.h5", "flow.vtr", "summary.png", "checkpoint.h5"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    import h5py
    import numpy as np

    with h5py.File(out / "run.h5", "r") as f:
        t = np.asarray(f["time_s"])
        from fowt.coupling.les import DEFAULT_LES_DURATION

        assert t[-1] == pytest.approx(DEFAULT_LES_DURATION, abs=0.5)   # the default case's 240 s
    summary = log.read_text().splitlines()[-1]
    assert re.search(r"\d+ passed", summary) and "failed" not in summary and "error" not in summary, summary
