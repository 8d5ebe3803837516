"""Fixtures of the Python binding tests: the built module, the CLI next to it, and a site bundle
of the sample apartment with builtin:prior decisions (made by the CLI, as a user would).

ctest (python/CMakeLists.txt) sets PYTHONPATH to the module's build folder and REASONNAVI_CLI to
the binary; run by hand, both default to <repo>/build."""

import os
import pathlib
import subprocess
import sys

import pytest

SOURCE = pathlib.Path(os.environ.get("REASONNAVI_SOURCE_DIR",
                                     pathlib.Path(__file__).resolve().parents[2]))
CLI = pathlib.Path(os.environ.get("REASONNAVI_CLI", SOURCE / "build" / "cli" / "reasonnavi"))
SCENE_DIR = SOURCE / "samples" / "apartment"
SCENE = SCENE_DIR / "scene.json"
MAP = "apartment"
GOALS = ["bed", "toilet", "tv", "couch", "chair"]  # The scene's fixed episodes.

try:
    import reasonnavi  # noqa: F401
except ImportError:
    sys.path.insert(0, str(SOURCE / "build" / "python"))


def run_cli(*args, cwd=None):
    """Runs the reasonnavi CLI; fails the test with its output if it exits non-zero."""
    proc = subprocess.run([str(CLI), *map(str, args)], cwd=cwd, capture_output=True, text=True)
    assert proc.returncode == 0, f"reasonnavi {' '.join(map(str, args))}:\n{proc.stdout}{proc.stderr}"
    return proc.stdout


@pytest.fixture(scope="session")
def bundle_path(tmp_path_factory):
    """site.db of the sample apartment with builtin:prior decisions for GOALS."""
    assert CLI.exists(), f"the reasonnavi CLI is not built at {CLI}"
    out = tmp_path_factory.mktemp("bundle") / "site.db"
    run_cli("preprocess", SCENE_DIR / "apartment.dxf", "--map-name", MAP, "-o", out)
    goal_flags = [a for g in GOALS for a in ("--goal", g)]
    run_cli("reason", out, *goal_flags, "--model", "builtin:prior", "--quiet")
    return out


@pytest.fixture(scope="session")
def scene():
    import reasonnavi as rn
    return rn.Scene.load(SCENE)
