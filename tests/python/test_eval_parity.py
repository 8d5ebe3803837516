"""A Python agent against the C++ one: episodes driven from Python (step by step, and through
World.run_episode) score exactly what `reasonnavi eval --agent reasonnavi --reasoner cached`
reports for the same episodes."""

import csv
import json

import pytest

import reasonnavi as rn
from conftest import MAP, SCENE_DIR, run_cli

EPISODES = 3


@pytest.fixture(scope="module")
def cli_eval(bundle_path, tmp_path_factory):
    out = tmp_path_factory.mktemp("eval")
    run_cli("eval", "--scenes", SCENE_DIR, "--bundle", bundle_path, "--agent", "reasonnavi",
            "--reasoner", "cached", "--episodes", EPISODES, "--jobs", 1, "--out", out, "--quiet",
            "--no-trajectories")
    summary = json.loads((out / "summary.json").read_text())["tasks"]["objnav"]
    with open(out / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return summary, rows


def python_agent_episode(world, episode, bundle, walls):
    """The executor driven from Python: reset, observe, step, act until the world is done."""
    goal = episode.goal.category
    nav = rn.Navigator(walls, bundle.waypoint(MAP, goal), goal,
                       rn.NavigatorConfig.for_sim(world.config))
    world.reset(episode)
    obs = world.observe()
    while not world.done:
        world.act(nav.step(obs).action)
        if not world.done:
            obs = world.observe()
    return world.result()


class NavigatorAgent:
    """The same executor as a Python agent for World.run_episode."""

    def __init__(self, bundle, walls, config):
        self.bundle, self.walls, self.config = bundle, walls, config

    def reset(self, goal, observation):
        self.nav = rn.Navigator(self.walls, self.bundle.waypoint(MAP, goal.category),
                                goal.category, self.config)

    def act(self, observation):
        return self.nav.step(observation).action


def test_python_episodes_score_what_reasonnavi_eval_reports(scene, bundle_path, cli_eval):
    summary, rows = cli_eval
    world = rn.World(scene)
    bundle = rn.Bundle.open(bundle_path)
    episodes = world.episodes(count=EPISODES)
    assert [e.id for e in episodes] == [r["episode"] for r in rows]
    stepped = [python_agent_episode(world, e, bundle, scene.walls) for e in episodes]
    agent = NavigatorAgent(bundle, scene.walls, rn.NavigatorConfig.for_sim(world.config))
    ran = [world.run_episode(e, agent) for e in episodes]
    for mine, runner, row in zip(stepped, ran, rows):
        assert (mine.success, mine.spl, mine.steps, mine.path_length_m) == \
            (runner.success, runner.spl, runner.steps, runner.path_length_m)
        assert int(mine.success) == int(row["success"]) and mine.steps == int(row["steps"])
        assert f"{mine.spl:.4f}" == row["spl"] and f"{mine.final_pose.x:.3f}" == row["final_x"]
    sr = sum(r.success for r in stepped) / EPISODES
    spl = sum(r.spl for r in stepped) / EPISODES
    assert sr == summary["SR"] and spl == pytest.approx(summary["SPL"], rel=0, abs=1e-12)
    assert summary["SR"] > 0  # A run that fails everywhere would compare nothing.
