"""``fowt report`` renders its Q-criterion figure off-screen on a machine without a display, without VTK's
"bad X server connection" warning (VTK writes it from C++ to the process's stderr, so the render runs in a
subprocess whose stderr is read whole)."""

import os
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"

SCRIPT = r"""
import numpy as np
from fowt.post.fields import RectField
from fowt.post.vortex import headless_render_window, lamb_oseen_velocity, render_q
x = y = np.linspace(-6.0, 6.0, 61)
z = np.linspace(0.0, 1.0, 3)
X, Y, _ = np.meshgrid(x, y, z, indexing="ij")
fld = RectField(x, y, z, {"U": lamb_oseen_velocity(X, Y, 50.0, 2.0)})
out = render_q(fld, "q.png", None, title="Lamb-Oseen", window_size=(400, 300))
import os
print("window", os.environ.get("VTK_DEFAULT_OPENGL_WINDOW"))
import matplotlib.image as mpimg
img = mpimg.imread("q.png")
print("coloured", float(np.mean(np.ptp(img[..., :3], axis=2) > 0.1)))
"""


def test_render_without_display_has_no_x_server_warning(tmp_path):
    env = {k: v for k, v in os.environ.items()
           if k not in ("DISPLAY", "WAYLAND_DISPLAY", "VTK_DEFAULT_OPENGL_WINDOW", "PYVISTA_OFF_SCREEN")}
    env["PYTHONPATH"] = str(SRC)
    proc = subprocess.run([sys.executable, "-c", SCRIPT], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "bad X server" not in proc.stderr and "WARN" not in proc.stderr, proc.stderr
    lines = dict(line.split(" ", 1) for line in proc.stdout.splitlines() if " " in line)
    assert lines["window"] in ("vtkEGLRenderWindow", "vtkOSOpenGLRenderWindow")
    assert float(lines["coloured"]) > 0.005   # the iso-surface was really drawn (viridis pixels on white)


def test_a_display_or_a_user_choice_is_left_alone(monkeypatch):
    from fowt.post.vortex import headless_render_window

    monkeypatch.setenv("VTK_DEFAULT_OPENGL_WINDOW", "vtkXOpenGLRenderWindow")
    assert headless_render_window() is None
    assert os.environ["VTK_DEFAULT_OPENGL_WINDOW"] == "vtkXOpenGLRenderWindow"
    monkeypatch.delenv("VTK_DEFAULT_OPENGL_WINDOW")
    monkeypatch.setenv("DISPLAY", ":0")
    assert headless_render_window() is None and "VTK_DEFAULT_OPENGL_WINDOW" not in os.environ
