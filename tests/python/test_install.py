"""The module's install rule: `cmake --install BUILD --prefix P` puts the module and its stub in
P/<REASONNAVI_PYTHON_INSTALL_DIR>, and the installed copy imports and works without the build
tree, also after the prefix is moved (it finds the shared module libraries through its run
path, relative to itself)."""

import os
import pathlib
import subprocess
import sys

import pytest

BUILD = os.environ.get("REASONNAVI_BUILD_DIR")
CMAKE = os.environ.get("CMAKE_COMMAND", "cmake")
INSTALL_DIR = os.environ.get("REASONNAVI_PYTHON_INSTALL_DIR")


@pytest.mark.skipif(not BUILD or not INSTALL_DIR, reason="run by ctest (needs the build folder)")
def test_installed_module_imports_from_the_prefix(tmp_path):
    installed = tmp_path / "installed"
    proc = subprocess.run([CMAKE, "--install", BUILD, "--prefix", str(installed)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    prefix = installed.rename(tmp_path / "moved")
    site = prefix / INSTALL_DIR
    assert sorted(p.name.split(".")[0] + p.suffix for p in site.iterdir()) == \
        ["reasonnavi.pyi", "reasonnavi.so"]
    code = ("import reasonnavi as rn, pathlib, sys; "
            "assert pathlib.Path(rn.__file__).parent == pathlib.Path(sys.argv[1]); "
            "print(rn.CameraIntrinsics.from_hfov().fx)")
    env = dict(os.environ, PYTHONPATH=str(site))
    run = subprocess.run([sys.executable, "-c", code, str(site)], capture_output=True, text=True,
                         env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert float(run.stdout) == pytest.approx(320 / 0.8243, rel=1e-3)  # 320 / tan(79/2 deg)
