"""Observation, Detection and Navigator: numpy in (one copy) and out (views), detections as
dicts or classes, the step result, and input errors named by field."""

import numpy as np
import pytest

import reasonnavi as rn
from conftest import MAP


def detection_dicts(obs):
    return [{"category": d.category, "box": d.box, "score": d.score,
             "mask": None if d.mask is None else np.array(d.mask)} for d in obs.detections]


def test_world_observation_depth_is_a_view_and_numpy_input_is_copied(scene):
    world = rn.World(scene)
    world.reset(world.episodes()[0])
    obs = world.observe()
    assert obs.depth.dtype == np.float32 and obs.depth.shape == (480, 640)
    assert obs.depth.ctypes.data == obs.depth.ctypes.data  # The same C++ buffer, not a copy.
    assert obs.depth.base is not None
    with pytest.raises(ValueError, match="read-only"):
        obs.depth[0, 0] = 1.0
    source = np.array(obs.depth, dtype=np.float64)  # Converted to float32 on the way in.
    built = rn.Observation(obs.pose, source, obs.intrinsics, detection_dicts(obs))
    assert np.array_equal(built.depth, obs.depth)
    source[:] = 0.0
    assert np.array_equal(built.depth, obs.depth)  # The Observation owns its own pixels.


def test_numpy_observations_drive_the_navigator_like_the_worlds(scene, bundle_path):
    """Two Navigators in lockstep, one fed the world's observations, one fed numpy copies with
    detections as dicts: the same action, velocity and phase at every step."""
    world = rn.World(scene)
    episode = world.episodes(count=2)[1]
    goal = episode.goal.category
    candidates = rn.Bundle.open(bundle_path).waypoint(MAP, goal)
    config = rn.NavigatorConfig.for_sim(world.config)
    config.continuous_control = True
    a = rn.Navigator(scene.walls, candidates, goal, config)
    b = rn.Navigator(scene.walls, candidates, goal, config)
    world.reset(episode)
    saw_detection = False
    while not world.done:
        obs = world.observe()
        copy = rn.Observation(obs.pose, np.array(obs.depth), obs.intrinsics, detection_dicts(obs),
                              step=obs.step, last_action_collided=obs.last_action_collided)
        saw_detection |= bool(obs.detections)
        ra, rb = a.step(obs), b.step(copy)
        assert (ra.action, ra.velocity, ra.phase, ra.status) == \
            (rb.action, rb.velocity, rb.phase, rb.status)
        assert ra.velocity is not None and isinstance(ra.action, rn.Action)
        world.act(ra.action)
    assert saw_detection and ra.status == "reached" and ra.phase == "done"
    assert world.result().success


def test_detection_classes_and_dicts_agree():
    mask = np.ones((2, 3), dtype=np.uint8)
    cls = rn.Detection("chair", (1, 2, 4, 4), 0.9, mask)
    assert cls.box == (1, 2, 4, 4) and cls.mask.shape == (2, 3) and cls.score == pytest.approx(0.9)
    depth = np.full((6, 8), 2.0, dtype=np.float32)
    cam = rn.CameraIntrinsics.from_hfov(width=8, height=6)
    obs = rn.Observation(rn.Pose2(1.0, 2.0), depth, cam,
                         [cls, {"category": "chair", "box": (1, 2, 4, 4), "score": 0.9,
                                "mask": mask}])
    [x, y] = obs.detections
    assert (x.category, x.box, x.score) == (y.category, y.box, y.score)
    assert np.array_equal(x.mask, y.mask)


def test_observation_errors_name_the_field():
    cam = rn.CameraIntrinsics.from_hfov(width=8, height=6)
    depth = np.ones((6, 8), dtype=np.float32)
    pose = rn.Pose2(0.0, 0.0)
    with pytest.raises(rn.InvalidArgumentError, match="depth: must be a 2-D array"):
        rn.Observation(pose, np.ones(48, dtype=np.float32), cam)
    with pytest.raises(ValueError, match="depth: is 8x5 but the intrinsics say 8x6"):
        rn.Observation(pose, np.ones((5, 8), dtype=np.float32), cam)
    with pytest.raises(rn.InvalidArgumentError, match="detections: unknown key 'bbox'"):
        rn.Observation(pose, depth, cam, [{"category": "bed", "bbox": (0, 0, 1, 1)}])
    with pytest.raises(rn.InvalidArgumentError, match=r"detections.box: \(0, 0, 9, 1\) is not "
                                                      "inside the 8x6 image"):
        rn.Observation(pose, depth, cam, [{"category": "bed", "box": (0, 0, 9, 1)}])
    with pytest.raises(rn.InvalidArgumentError, match="detections.mask: has 4 values, the box "
                                                      "needs 6"):
        rn.Observation(pose, depth, cam, [rn.Detection("bed", (0, 0, 3, 2), 1.0,
                                                       np.ones((2, 2), dtype=np.uint8))])
    with pytest.raises(rn.InvalidArgumentError, match="detections: each must be"):
        rn.Observation(pose, depth, cam, ["bed"])
    with pytest.raises(rn.InvalidArgumentError, match="width"):
        rn.CameraIntrinsics.from_hfov(width=0)


def test_grid_from_array_and_its_errors():
    cells = np.zeros((10, 12), dtype=np.uint8)
    cells[0, :] = 1
    grid = rn.OccupancyGrid.from_array(cells, 0.1, rn.Point2(-1.0, 2.0))
    assert (grid.rows, grid.cols, grid.resolution_m) == (10, 12, 0.1)
    assert np.array_equal(grid.cells, cells)
    c = grid.cell_center(9, 0)  # Bottom-left cell: row 9 is the bottom row.
    assert (c.x, c.y) == pytest.approx((-0.95, 2.05))
    cells[3, 4] = 7
    with pytest.raises(rn.InvalidArgumentError, match="cells: value 7 at index 40"):
        rn.OccupancyGrid.from_array(cells, 0.1)
    with pytest.raises(rn.InvalidArgumentError, match="resolution"):
        rn.OccupancyGrid.from_array(np.zeros((4, 4), dtype=np.uint8), 0.0)


def test_navigator_errors(scene):
    with pytest.raises(rn.InvalidArgumentError) as e:
        rn.Navigator(scene.walls, [], "bed")
    assert isinstance(e.value, ValueError) and "candidate" in str(e.value)
    config = rn.NavigatorConfig()
    config.replan_period_steps = 0
    with pytest.raises(rn.InvalidArgumentError, match="replan_period_steps"):
        rn.Navigator(scene.walls, [rn.GoalCandidate(rn.Point2(1.0, 1.0))], "bed", config)


def test_world_errors(scene):
    world = rn.World(scene)
    with pytest.raises(rn.FailedPreconditionError, match="call reset\\(episode\\) first"):
        world.observe()
    with pytest.raises(rn.InvalidArgumentError, match="fly"):
        world.episodes(task="fly")
    with pytest.raises(rn.InvalidArgumentError, match="count: must be >= 1, not 0"):
        world.episodes(count=0)
    episode = world.episodes()[0]

    class Raises:
        def act(self, observation):
            raise KeyError("the agent's own error")

    class ReturnsInt:
        def act(self, observation):
            return 1

    with pytest.raises(KeyError, match="the agent's own error"):
        world.run_episode(episode, Raises())
    with pytest.raises(TypeError, match="agent.act must return a reasonnavi.Action, not 1"):
        world.run_episode(episode, ReturnsInt())
    with pytest.raises(rn.NotFoundError, match="nowhere/scene.json"):
        rn.Scene.load("nowhere/scene.json")
