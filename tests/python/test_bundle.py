"""Bundle: maps, rooms, nodes, and the waypoint lookup of `reasonnavi navigate` (the human
override first), with errors as reasonnavi exceptions carrying the C++ message."""

import json
import shutil

import pytest

import reasonnavi as rn
from conftest import MAP, SCENE, run_cli


TEXT = "the bed by the window"


def grey_png(value):
    """A 4x4 grey PNG."""
    cv2 = pytest.importorskip("cv2")
    np = pytest.importorskip("numpy")
    return cv2.imencode(".png", np.full((4, 4, 3), value, np.uint8))[1].tobytes()


def with_text_and_image_goals(bundle_path, tmp_path):
    """A copy of the bundle with builtin:prior decisions for the text goal TEXT and the image
    goal view.png (category bed), made by `reasonnavi reason` as a user would."""
    path = tmp_path / "site.db"
    shutil.copy(bundle_path, path)
    image = tmp_path / "view.png"
    image.write_bytes(grey_png(90))
    run_cli("reason", path, "--text", TEXT, "--goal-image", image, "--goal-image-category", "bed",
            "--model", "builtin:prior", "--quiet")
    return path, image


def navigate_candidates(bundle, goal, out):
    """The candidates `reasonnavi navigate` gave the executor (episode.json)."""
    run_cli("navigate", bundle, "--goal", goal, "--scene", SCENE, "--out", out)
    return json.loads((out / "episode.json").read_text())["candidates"]


def test_maps_rooms_and_nodes_describe_the_sample(bundle_path):
    b = rn.Bundle.open(bundle_path)
    assert b.read_only and b.path == str(bundle_path)
    [summary] = b.maps()
    assert summary.name == MAP
    rooms, nodes = b.rooms(MAP), b.nodes(MAP)
    assert len(rooms) == summary.rooms >= 4 and len(nodes) == summary.nodes > len(rooms)
    assert [r.number for r in rooms] == [r.id + 1 for r in rooms]
    assert all(len(r.polygon) >= 3 and r.area_m2 > 0 for r in rooms)
    assert {n.room for n in nodes} - {None} <= {r.id for r in rooms}
    grid = b.grid(MAP)
    assert grid.cells.shape == (grid.rows, grid.cols) and grid.resolution_m == pytest.approx(0.05)


@pytest.mark.parametrize("goal", ["bed", "toilet"])
def test_waypoint_is_the_lookup_of_navigate(bundle_path, goal, tmp_path):
    ours = rn.Bundle.open(bundle_path).waypoint(MAP, goal)
    theirs = navigate_candidates(bundle_path, goal, tmp_path / goal)
    assert [c.label for c in ours] == [label for _, _, label in theirs]
    assert [(c.position.x, c.position.y) for c in ours] == \
        [(pytest.approx(x, abs=1e-9), pytest.approx(y, abs=1e-9)) for x, y, _ in theirs]
    assert ours[0].label == "cached decision"


def test_override_comes_first_for_python_and_the_cli(bundle_path, tmp_path):
    path = tmp_path / "site.db"
    shutil.copy(bundle_path, path)
    b = rn.Bundle.open(path, read_only=False)
    before = b.waypoint(MAP, "bed")[0].position
    node = next(n for n in b.nodes(MAP) if n.position != before and n.room is not None)
    assert b.override_node(MAP, "bed", node.id, note="from pytest") == node.position
    [override] = b.waypoint(MAP, "bed")  # An override has no alternatives.
    assert override.position == node.position and override.label == "cached override"
    theirs = navigate_candidates(path, "bed", tmp_path / "nav")
    [(x, y, label)] = theirs
    assert (override.position.x, override.position.y, override.label) == \
        (pytest.approx(x, abs=1e-9), pytest.approx(y, abs=1e-9), label)
    b.clear_override(MAP, "bed")
    assert b.waypoint(MAP, "bed")[0].position == before


def test_read_only_bundle_refuses_an_override(bundle_path):
    b = rn.Bundle.open(bundle_path)
    with pytest.raises(rn.PermissionDeniedError) as e:
        b.override_node(MAP, "bed", 0)
    assert isinstance(e.value, PermissionError) and e.value.code == "permission_denied"
    assert str(e.value) == f"{bundle_path}: bundle opened read-only, cannot override a waypoint"


def test_open_errors_name_the_file(tmp_path):
    with pytest.raises(rn.NotFoundError, match="missing.db: no such bundle"):
        rn.Bundle.open(tmp_path / "missing.db")
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"not sqlite at all, long enough to have a header" * 4)
    with pytest.raises(rn.DataLossError, match="junk.db: not an SQLite database") as e:
        rn.Bundle.open(junk)
    assert e.value.code == "data_loss" and isinstance(e.value, rn.Error)


def test_lookup_errors_name_the_map_and_goal(bundle_path):
    b = rn.Bundle.open(bundle_path)
    with pytest.raises(rn.NotFoundError, match="no map named 'attic' \\(maps: 'apartment'\\)"):
        b.rooms("attic")
    with pytest.raises(LookupError, match="no cached decision for object goal 'piano' on map 'apartment'"):
        b.waypoint(MAP, "piano")

def test_override_errors(bundle_path, tmp_path):
    path = tmp_path / "site.db"
    shutil.copy(bundle_path, path)
    b = rn.Bundle.open(path, read_only=False)
    with pytest.raises(rn.NotFoundError, match="no object goal 'piano' on map 'apartment'"):
        b.override_node(MAP, "piano", 0)
    with pytest.raises(rn.NotFoundError, match="no text goal 'a purple unicorn' on map"):
        b.override_node(MAP, "bed", 0, text="a purple unicorn")
    with pytest.raises(rn.NotFoundError, match="no image goal [0-9a-f]{12} .*on map"):
        b.clear_override(MAP, image=b"\x89PNG not a goal of this bundle")
    with pytest.raises(ValueError, match="give text or an image"):
        b.override_node(MAP, "bed", 0, text="the bed", image=b"png")
    with pytest.raises(ValueError, match="has no node 100000"):
        b.override_node(MAP, "bed", 100000)
    assert b.waypoint(MAP, "bed")[0].label == "cached decision"  # Nothing was written.


def test_text_and_image_goals_are_looked_up_by_what_they_are(bundle_path, tmp_path):
    """A text goal by its description, an image goal by its image's hash: the lookup of
    `reasonnavi navigate --text/--goal-image`; a goal without a decision is an error naming it."""
    path, image = with_text_and_image_goals(bundle_path, tmp_path)
    text = TEXT
    other = grey_png(91)
    b = rn.Bundle.open(path)
    ours = b.waypoint(MAP, text=text)
    out = tmp_path / "nav"
    run_cli("navigate", path, "--goal", "bed", "--text", text, "--scene", SCENE, "--out", out)
    episode = json.loads((out / "episode.json").read_text())
    assert episode["goal_kind"] == "text" and episode["goal_text"] == text
    assert [(c.position.x, c.position.y, c.label) for c in ours] == \
        [(pytest.approx(x, abs=1e-9), pytest.approx(y, abs=1e-9), label)
         for x, y, label in episode["candidates"]]
    by_path = b.waypoint(MAP, image_path=image)
    assert by_path[0].label == "cached decision"
    assert [c.position for c in b.waypoint(MAP, image=image.read_bytes())] == \
        [c.position for c in by_path]
    with pytest.raises(LookupError, match="no cached decision for image goal [0-9a-f]{12}"):
        b.waypoint(MAP, "bed", image=other)
    with pytest.raises(LookupError, match="no cached decision for text goal 'a purple unicorn'"):
        b.waypoint(MAP, "bed", text="a purple unicorn")
    fallback = b.waypoint(MAP, "bed", text="a purple unicorn", category_fallback=True)
    assert fallback[0].label == "cached decision (category fallback)"
    with pytest.raises(rn.NotFoundError, match="absent.png"):
        b.waypoint(MAP, image_path=tmp_path / "absent.png")
    with pytest.raises(ValueError, match="give text or an image"):
        b.waypoint(MAP, text=text, image_path=image)


def test_text_and_image_goals_take_overrides_as_the_lookup_finds_them(bundle_path, tmp_path):
    """override_node and clear_override name a text or image goal the way waypoint does; the
    override reaches that goal only (not its category's object goal), for Python and the CLI."""
    path, image = with_text_and_image_goals(bundle_path, tmp_path)
    text = TEXT
    b = rn.Bundle.open(path, read_only=False)
    object_before = b.waypoint(MAP, "bed")[0].position
    text_before = b.waypoint(MAP, text=text)[0].position
    image_before = b.waypoint(MAP, image_path=image)[0].position
    taken = [object_before, text_before, image_before]
    free = [n for n in b.nodes(MAP) if n.position not in taken and n.room is not None]
    by_text, by_image = free[0], free[1]

    assert b.override_node(MAP, "", by_text.id, text=text, note="text") == by_text.position
    assert b.override_node(MAP, "", by_image.id, image=image.read_bytes()) == by_image.position
    [text_override] = b.waypoint(MAP, text=text)
    assert text_override.position == by_text.position
    assert text_override.label == "cached override"
    [image_override] = b.waypoint(MAP, image_path=image)
    assert image_override.position == by_image.position
    assert b.waypoint(MAP, "bed")[0].position == object_before  # The object goal is untouched.
    out = tmp_path / "nav"
    run_cli("navigate", path, "--goal", "bed", "--text", text, "--scene", SCENE, "--out", out)
    [(x, y, label)] = json.loads((out / "episode.json").read_text())["candidates"]
    assert (x, y, label) == (pytest.approx(by_text.position.x, abs=1e-9),
                             pytest.approx(by_text.position.y, abs=1e-9), "cached override")

    b.clear_override(MAP, text=text)
    assert b.waypoint(MAP, text=text)[0].position == text_before
    assert b.waypoint(MAP, image_path=image)[0].position == by_image.position
    b.clear_override(MAP, image_path=image, note="back to the decision")
    assert b.waypoint(MAP, image_path=image)[0].position == image_before
