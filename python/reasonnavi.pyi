"""Type stubs of the reasonnavi module (python/bindings*.cpp).

Units are SI (metres, radians); the world frame is x east, y north, yaw CCW from +x
(docs/design.md §4). Every function that can fail raises a subclass of reasonnavi.Error whose
text is the C++ error message unchanged.
"""

from __future__ import annotations

import os
from typing import Any, Iterator, Optional, Protocol, Sequence, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, os.PathLike[str]]

# --- errors --------------------------------------------------------------------------------

class Error(RuntimeError):
    """A reasonnavi error; `code` names its ErrorCode (docs/design.md §6.1)."""
    code: str

class InvalidArgumentError(Error, ValueError):
    """Malformed input: a file, field or value that cannot be accepted."""

class NotFoundError(Error, LookupError):
    """A named file, map, goal or room does not exist."""

class FailedPreconditionError(Error):
    """Valid input in the wrong state."""

class UnavailableError(Error):
    """Transient; a retry may succeed (e.g. a busy bundle)."""

class DeadlineExceededError(Error):
    """A time limit passed."""

class ResourceExhaustedError(Error):
    """A quota, budget or size limit was hit."""

class PermissionDeniedError(Error, PermissionError):
    """Not allowed (read-only bundle, unwritable file)."""

class DataLossError(Error):
    """Stored data is corrupt or truncated."""

class InternalError(Error):
    """A broken invariant in reasonnavi."""

# --- core ----------------------------------------------------------------------------------

class Action:
    """The Habitat ObjectNav action space (forward 0.25 m, turn 30 degrees, stop); a pybind11
    enum (int(action) gives 0..3)."""
    STOP: Action
    MOVE_FORWARD: Action
    TURN_LEFT: Action
    TURN_RIGHT: Action
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...
    def __int__(self) -> int: ...

class Point2:
    """A world point [m]."""
    x: float
    y: float
    def __init__(self, x: float, y: float) -> None: ...
    def __iter__(self) -> Iterator[float]: ...

class Pose2:
    """A world pose: x, y [m], yaw [rad]."""
    x: float
    y: float
    yaw: float
    def __init__(self, x: float, y: float, yaw: float = 0.0) -> None: ...
    def __iter__(self) -> Iterator[float]: ...

class OccupancyGrid:
    """A static map (ROS map_server frame: origin = lower-left corner, row 0 at the top)."""
    @staticmethod
    def from_array(cells: npt.ArrayLike, resolution_m: float,
                   origin: Point2 = ...) -> OccupancyGrid:
        """Copies a rows x cols uint8 array (0 free, 1 occupied, 2 unknown).

        Raises InvalidArgumentError naming the field (cells, rows, cols, resolution_m)."""
    @property
    def rows(self) -> int: ...
    @property
    def cols(self) -> int: ...
    @property
    def resolution_m(self) -> float: ...
    @property
    def origin(self) -> Point2: ...
    @property
    def cells(self) -> npt.NDArray[np.uint8]:
        """rows x cols read-only view of the cells (no copy; keeps the grid alive)."""
    def cell_center(self, row: int, col: int) -> Point2:
        """World position [m] of a cell's centre."""

class CameraIntrinsics:
    """A pinhole depth camera looking along the agent's heading."""
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    mount_height_m: float
    min_depth_m: float
    max_depth_m: float
    def __init__(self) -> None: ...
    @staticmethod
    def from_hfov(width: int = 640, height: int = 480, hfov_deg: float = 79.0,
                  mount_height_m: float = 0.88, min_depth_m: float = 0.5,
                  max_depth_m: float = 5.0) -> CameraIntrinsics:
        """Square pixels, principal point at the centre. Raises InvalidArgumentError."""

class Detection:
    """A detected object in the depth image's pixel frame; box is half-open [x0, x1)."""
    category: str
    score: float
    def __init__(self, category: str, box: Sequence[int], score: float = 1.0,
                 mask: Optional[npt.ArrayLike] = None) -> None:
        """mask: (y1 - y0) x (x1 - x0) uint8, 1 = object pixel. Raises InvalidArgumentError."""
    @property
    def box(self) -> tuple[int, int, int, int]: ...
    @property
    def mask(self) -> Optional[npt.NDArray[np.uint8]]: ...

DetectionLike = Union[Detection, dict[str, Any]]

class Observation:
    """What the agent senses at one step (docs/design.md §4.5).

    Built here, `depth` (height x width, float32 [m]; other dtypes are converted) is copied once
    into the C++ DepthImage, which owns its pixels. Observations from World.observe() are never
    copied: `depth` is a view and Navigator.step() reads the C++ object directly."""
    def __init__(self, pose: Pose2, depth: npt.ArrayLike, intrinsics: CameraIntrinsics,
                 detections: Sequence[DetectionLike] = ..., step: int = 0,
                 last_action_collided: bool = False) -> None:
        """detections: Detection objects or dicts {category, box: (x0, y0, x1, y1), score,
        mask}. Raises InvalidArgumentError naming the field (depth, detections.box,
        detections.mask) when shapes disagree with the intrinsics or the box."""
    @property
    def step(self) -> int: ...
    @property
    def pose(self) -> Pose2: ...
    @property
    def intrinsics(self) -> CameraIntrinsics: ...
    @property
    def detections(self) -> list[Detection]: ...
    @property
    def last_action_collided(self) -> bool: ...
    @property
    def depth(self) -> npt.NDArray[np.float32]:
        """height x width read-only view [m] (no copy; keeps the observation alive)."""
    @property
    def rgb(self) -> Optional[npt.NDArray[np.uint8]]:
        """height x width x 3 read-only view, or None when the camera has no colour."""

# --- the evaluation world ------------------------------------------------------------------

class SceneObject:
    """An object instance of a scene."""
    @property
    def id(self) -> str: ...
    @property
    def category(self) -> str: ...
    @property
    def height_m(self) -> float: ...
    @property
    def attributes(self) -> dict[str, str]: ...
    @property
    def description(self) -> str: ...
    @property
    def polygon(self) -> list[Point2]: ...

class Scene:
    """An evaluation scene (scene.json, format reasonnavi-scene/1)."""
    @staticmethod
    def load(path: PathLike) -> Scene:
        """Reads scene.json and its map. Raises NotFoundError, InvalidArgumentError."""
    @property
    def name(self) -> str: ...
    @property
    def file(self) -> os.PathLike[str]: ...
    @property
    def walls(self) -> OccupancyGrid:
        """The static map (unknown = wall): what a deployed robot would have."""
    @property
    def objects(self) -> list[SceneObject]: ...

class DetectorConfig:
    """The simulated detector's error model (default: the simulator's noisy one)."""
    miss_rate: float
    false_positive_rate: float
    confusion_rate: float
    max_range_m: float
    min_pixels: int
    min_score: float
    def __init__(self) -> None: ...
    @staticmethod
    def perfect() -> DetectorConfig:
        """No misses, no false positives, no confusion (`--detector perfect`)."""

class SimConfig:
    """Agent, camera and detector of a World (Habitat ObjectNav defaults)."""
    detector: DetectorConfig
    detections: bool
    max_steps: int
    def __init__(self) -> None: ...

class SuccessConfig:
    """The success rule: STOP within success_distance_m of a target, in view."""
    success_distance_m: float
    def __init__(self) -> None: ...

class GoalSpec:
    """An episode's goal."""
    @property
    def category(self) -> str: ...
    @property
    def text(self) -> str: ...

class Episode:
    """One navigation episode."""
    @property
    def id(self) -> str: ...
    @property
    def index(self) -> int: ...
    @property
    def goal(self) -> GoalSpec: ...
    @property
    def targets(self) -> list[int]: ...
    @property
    def start(self) -> Pose2: ...
    @property
    def start_geodesic_m(self) -> float: ...
    @property
    def seed(self) -> int: ...

class StepOutcome:
    """What one action did."""
    @property
    def collided(self) -> bool: ...
    @property
    def done(self) -> bool: ...
    @property
    def moved_m(self) -> float: ...

class EpisodeResult:
    """Habitat metrics of one episode (sim/metrics.hpp)."""
    @property
    def episode_id(self) -> str: ...
    @property
    def success(self) -> bool: ...
    @property
    def spl(self) -> float: ...
    @property
    def soft_spl(self) -> float: ...
    @property
    def d0_m(self) -> float: ...
    @property
    def dtg_m(self) -> float: ...
    @property
    def path_length_m(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def collisions(self) -> int: ...
    @property
    def stop_called(self) -> bool: ...
    @property
    def final_pose(self) -> Pose2: ...
    @property
    def target_ids(self) -> list[str]: ...
    @property
    def agent_error(self) -> str: ...

class Agent(Protocol):
    """What World.run_episode drives; reset() is optional."""
    def reset(self, goal: GoalSpec, observation: Observation) -> None: ...
    def act(self, observation: Observation) -> Action: ...

class World:
    """The simulated world of one scene, and the episode under way."""
    def __init__(self, scene: Scene, config: SimConfig = ...) -> None:
        """Raises InvalidArgumentError (config, scene), FailedPreconditionError."""
    @property
    def config(self) -> SimConfig: ...
    @property
    def intrinsics(self) -> CameraIntrinsics: ...
    def episodes(self, task: str = "objnav", count: int = 1, seed: int = 1, fixed: bool = True,
                 success: SuccessConfig = ...) -> list[Episode]:
        """The episodes `reasonnavi eval --episodes count --seed seed` runs on this scene: its
        fixed episodes of `task` first, then generated ones. Raises InvalidArgumentError
        (task, count < 1), FailedPreconditionError (no feasible goal)."""
    def reset(self, episode: Episode, success: SuccessConfig = ...) -> None:
        """Starts `episode` (the agent at its start, the detector seeded by it)."""
    def observe(self) -> Observation:
        """Depth, pose and detections now. Raises FailedPreconditionError before reset()."""
    def act(self, action: Action) -> StepOutcome:
        """Applies one action. Raises FailedPreconditionError before reset()."""
    @property
    def done(self) -> bool: ...
    @property
    def pose(self) -> Pose2: ...
    @property
    def steps(self) -> int: ...
    def result(self) -> EpisodeResult:
        """The metrics of the episode so far, scored like `reasonnavi eval`."""
    def run_episode(self, episode: Episode, agent: Agent,
                    success: SuccessConfig = ...) -> EpisodeResult:
        """The evaluation runner's own episode loop (sim::RunEpisode) with a Python agent. An
        exception the agent raises propagates; act() returning anything but an Action raises
        TypeError."""

# --- deployment ----------------------------------------------------------------------------

class MapSummary:
    """One floor of a bundle."""
    @property
    def name(self) -> str: ...
    @property
    def rooms(self) -> int: ...
    @property
    def nodes(self) -> int: ...
    @property
    def content_sha256(self) -> str: ...
    @property
    def resolution_m(self) -> float: ...

class Room:
    """A room of a map; number = id + 1, as drawn for people and MLLMs."""
    @property
    def id(self) -> int: ...
    @property
    def number(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def type(self) -> str: ...
    @property
    def area_m2(self) -> float: ...
    @property
    def centroid(self) -> Point2: ...
    @property
    def label_point(self) -> Point2: ...
    @property
    def polygon(self) -> list[Point2]:
        """The outer boundary (CCW, not closed) [m]."""

class NavNode:
    """A navigation node."""
    @property
    def id(self) -> int: ...
    @property
    def number(self) -> int: ...
    @property
    def position(self) -> Point2: ...
    @property
    def room(self) -> Optional[int]:
        """The room id, or None outside every room."""

class GoalCandidate:
    """A goal point for the Navigator, ranked best first."""
    position: Point2
    score: float
    label: str
    def __init__(self, position: Point2, score: float = 1.0, label: str = "") -> None: ...

class Bundle:
    """A site bundle (one SQLite file). Not thread-safe: open one per thread."""
    @staticmethod
    def open(path: PathLike, read_only: bool = True) -> Bundle:
        """Raises NotFoundError, PermissionDeniedError, DataLossError,
        FailedPreconditionError, UnavailableError; messages name the file."""
    @property
    def path(self) -> str: ...
    @property
    def read_only(self) -> bool: ...
    def maps(self) -> list[MapSummary]:
        """The maps, ordered by id."""
    def rooms(self, map: str) -> list[Room]:
        """Raises NotFoundError naming the map and the maps present."""
    def nodes(self, map: str) -> list[NavNode]:
        """Raises NotFoundError naming the map and the maps present."""
    def grid(self, map: str) -> OccupancyGrid:
        """The map's static occupancy grid."""
    def waypoint(self, map: str, goal: str = "", *, text: str = "", image: bytes | None = None,
                 image_path: str | os.PathLike[str] | None = None,
                 category_fallback: bool = False) -> list[GoalCandidate]:
        """The candidates of `reasonnavi navigate` for a goal: the human override first, then
        the cached decision, then its node alternatives. An object goal is found by its
        category `goal`, a text goal by `text` (exactly), an image goal by the SHA-256 of
        `image` (PNG or JPEG bytes, kept as `reason --goal-image` keeps them) or of the file
        `image_path` (read as `reason` reads it: other formats re-encoded as PNG); a text or
        image goal gets its category's decision only with category_fallback. Raises NotFoundError (map, goal, or
        no usable decision; the message names the goal), InvalidArgumentError (no goal, text
        and image together, an unreadable image)."""
    def override_node(self, map: str, goal: str, node: int, note: str = "", *, text: str = "",
                      image: bytes | None = None,
                      image_path: str | os.PathLike[str] | None = None) -> Point2:
        """Review edit (audited): the goal's waypoint becomes NavNode `node`; returns its
        position. The goal is named as for waypoint: an object goal by its category `goal`, a
        text goal by `text`, an image goal by `image` or `image_path` (`goal` may then be "");
        an image goal's newest row gets the override, the one the lookup consults first.
        Raises PermissionDeniedError (read-only), NotFoundError (map, goal),
        InvalidArgumentError (node out of range, text and image together)."""
    def clear_override(self, map: str, goal: str = "", note: str = "", *, text: str = "",
                       image: bytes | None = None,
                       image_path: str | os.PathLike[str] | None = None) -> None:
        """Removes the goal's overrides (audited), so decisions apply again; the goal is named
        as for waypoint (every row of an image goal is cleared). Raises
        PermissionDeniedError (read-only), NotFoundError (map, goal)."""

class NavigatorConfig:
    """The executor's settings (executor/navigator.hpp); the rest keep their C++ defaults."""
    paper_mode: bool
    verify_target: bool
    continuous_control: bool
    max_steps: int
    forward_step_m: float
    turn_angle_rad: float
    replan_period_steps: int
    waypoint_lookahead_m: float
    max_linear_mps: float
    max_angular_radps: float
    def __init__(self) -> None: ...
    @staticmethod
    def for_sim(sim: SimConfig = ..., success: SuccessConfig = ...,
                paper_mode: bool = False) -> NavigatorConfig:
        """Defaults in the simulator's action space, as `reasonnavi eval` configures them."""

class StepResult:
    """One Navigator decision."""
    @property
    def action(self) -> Action: ...
    @property
    def velocity(self) -> Optional[tuple[float, float]]:
        """(linear [m/s], angular [rad/s] CCW) with continuous_control, else None."""
    @property
    def phase(self) -> str:
        """navigate, verify_approach, verify_scan, approach_target, recovery or done."""
    @property
    def status(self) -> str:
        """running, reached or failed."""
    @property
    def reason(self) -> str:
        """Why it failed (none while running or reached)."""
    @property
    def message(self) -> str: ...
    @property
    def candidate_index(self) -> int: ...
    @property
    def goal(self) -> Point2: ...
    @property
    def waypoint(self) -> Point2: ...

class Navigator:
    """The online executor for one episode (executor/navigator.hpp). Not thread-safe: step()
    releases the GIL, so do not call it on one Navigator from two threads."""
    def __init__(self, static_grid: OccupancyGrid, candidates: Sequence[GoalCandidate],
                 goal: str, config: NavigatorConfig = ...) -> None:
        """Raises InvalidArgumentError (grid, config field, no candidates, empty goal)."""
    def step(self, observation: Observation) -> StepResult:
        """One decision; releases the GIL. Never raises."""
    @property
    def candidates(self) -> list[GoalCandidate]: ...
