"""examples/navigate_episode.py, as the README runs it, and its error path."""

import os
import subprocess
import sys

import reasonnavi as rn
from conftest import SCENE, SOURCE

EXAMPLE = SOURCE / "examples" / "navigate_episode.py"


def run_example(*args):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.run([sys.executable, str(EXAMPLE), *map(str, args)], capture_output=True,
                          text=True, env=env)


def test_example_runs_the_first_eval_episode(bundle_path, scene):
    proc = run_example(bundle_path, SCENE)
    assert proc.returncode == 0, proc.stderr
    world = rn.World(scene)
    episode = world.episodes()[0]
    first = rn.Bundle.open(bundle_path).waypoint("apartment", episode.goal.category)[0]
    lines = proc.stdout.splitlines()
    assert lines[0].startswith(f"{episode.id}: goal '{episode.goal.category}', waypoint "
                               f"({first.position.x:.2f}, {first.position.y:.2f}) from "
                               "cached decision")
    assert lines[1].startswith("executor: reached")
    assert lines[2].startswith("success 1  SPL ")


def test_example_reports_a_missing_bundle(tmp_path):
    proc = run_example(tmp_path / "none.db", SCENE)
    assert proc.returncode == 1
    assert proc.stderr.strip() == f"navigate_episode: {tmp_path / 'none.db'}: no such bundle"
