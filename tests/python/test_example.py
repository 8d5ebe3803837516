"""The README's Python commands, run as written (build/ paths mapped to this build), and
examples/navigate_episode.py's error path."""

import os
import pathlib
import re
import subprocess
import sys

import reasonnavi as rn
from conftest import CLI, SCENE, SCENE_DIR, SOURCE, run_cli

EXAMPLE = SOURCE / "examples" / "navigate_episode.py"
MODULE_DIR = pathlib.Path(rn.__file__).parent


def readme_python_section():
    text = (SOURCE / "README.md").read_text(encoding="utf-8")
    section = text.split("### Python\n", 1)[1].split("\n## ", 1)[0]
    commands = section.split("```\n", 2)[1]  # The first plain fenced block.
    return section, [line for line in commands.splitlines() if line.strip()]


def as_built(line):
    """A README line with build/ and the repository's folders mapped to this build."""
    line = line.replace("build/cli/reasonnavi", str(CLI)).replace("build/python", str(MODULE_DIR))
    line = line.replace("/usr/bin/python3", sys.executable)
    return re.sub(r"(?<![\w/])(samples|examples)/", lambda m: f"{SOURCE}/{m.group(1)}/", line)


def test_readme_commands_print_what_the_readme_says(tmp_path):
    section, commands = readme_python_section()
    assert len(commands) == 3 and "examples/navigate_episode.py" in commands[2]
    outputs = []
    for line in commands:
        proc = subprocess.run(["bash", "-c", as_built(line)], cwd=tmp_path, capture_output=True,
                              text=True)
        assert proc.returncode == 0, f"{line}\n{proc.stdout}{proc.stderr}"
        outputs.append(proc.stdout)
    claimed = re.search(r"and `(success 1  SPL [0-9.]+  steps \d+)`", section).group(1)
    lines = outputs[2].splitlines()
    assert "from cached decision" in lines[0] and lines[1].startswith("executor: reached")
    assert lines[2].startswith(claimed + "  path ")
    # "the first episode of reasonnavi eval --scenes samples/apartment ... --bundle site.db"
    run_cli("eval", "--scenes", SCENE_DIR, "--agent", "reasonnavi", "--reasoner", "cached",
            "--bundle", tmp_path / "site.db", "--episodes", 1, "--out", tmp_path / "ev",
            "--quiet", "--no-trajectories")
    row = (tmp_path / "ev" / "episodes.csv").read_text().splitlines()[1].split(",")
    header = (tmp_path / "ev" / "episodes.csv").read_text().splitlines()[0].split(",")
    eval_row = dict(zip(header, row))
    assert claimed == f"success {eval_row['success']}  SPL {eval_row['spl']}  steps {eval_row['steps']}"


def test_example_reports_a_missing_bundle(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(MODULE_DIR))
    proc = subprocess.run([sys.executable, str(EXAMPLE), str(tmp_path / "none.db"), str(SCENE)],
                          capture_output=True, text=True, env=env)
    assert proc.returncode == 1
    assert proc.stderr.strip() == f"navigate_episode: {tmp_path / 'none.db'}: no such bundle"
