#!/usr/bin/env python3
"""Cached deployment from Python: open a site bundle, look up the waypoint of a goal (the human
override first, then the cached decision), and drive the executor through one episode of the
evaluation world, the same episode `reasonnavi eval --episodes 1` runs first.

Usage (from the repository, after building; see the README's "Use it from your robot"):
  PYTHONPATH=build/python /usr/bin/python3 examples/navigate_episode.py \
      site.db samples/apartment/scene.json [--map apartment]
"""

import argparse
import sys

import reasonnavi as rn


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bundle", help="site bundle with cached decisions (opened read-only)")
    parser.add_argument("scene", help="scene.json of the evaluation world")
    parser.add_argument("--map", default=None, help="map name in the bundle (default: the scene's)")
    parser.add_argument("--episode", type=int, default=0, help="which of eval's episodes")
    args = parser.parse_args()

    try:
        bundle = rn.Bundle.open(args.bundle, read_only=True)
        scene = rn.Scene.load(args.scene)
        world = rn.World(scene)
        episode = world.episodes(count=args.episode + 1)[args.episode]
        goal = episode.goal.category
        candidates = bundle.waypoint(args.map or scene.name, goal)
    except rn.Error as e:
        print(f"navigate_episode: {e}", file=sys.stderr)
        return 1
    print(f"{episode.id}: goal '{goal}', waypoint ({candidates[0].position.x:.2f}, "
          f"{candidates[0].position.y:.2f}) from {candidates[0].label}, "
          f"{len(candidates) - 1} alternatives")

    # The static map is what a robot has; the executor never sees the scene's objects.
    nav = rn.Navigator(scene.walls, candidates, goal, rn.NavigatorConfig.for_sim(world.config))
    world.reset(episode)
    observation = world.observe()
    while not world.done:
        step = nav.step(observation)  # Reads the C++ observation: no copy of the depth image.
        world.act(step.action)
        if not world.done:
            observation = world.observe()
    result = world.result()
    print(f"executor: {step.status} ({step.message})")
    print(f"success {int(result.success)}  SPL {result.spl:.4f}  steps {result.steps}  "
          f"path {result.path_length_m:.2f} m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
