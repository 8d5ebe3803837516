#!/usr/bin/python3
"""Draw a `reasonnavi export --nav2 DIR` export: the route graph and the goal poses over the map.

Usage: scripts/nav2_render.py DIR OUT.png [--width PX]

Reads DIR/map.yaml + the image it names (map_server trinary), DIR/route_graph.geojson (nav2_route
shape) and, when present, DIR/goal_poses.yaml. Room nodes are blue, door nodes orange, via nodes
grey; edges are green; goal poses are red arrows. Needs numpy, OpenCV (cv2) and PyYAML
(Debian: python3-numpy, python3-opencv, python3-yaml).
"""
import argparse
import json
import math
import pathlib

import cv2
import yaml

COLOURS = {"room": (200, 90, 20), "door": (0, 140, 255), "via": (120, 120, 120)}


def load_map(directory):
    spec = yaml.safe_load((directory / "map.yaml").read_text())
    image = cv2.imread(str(directory / spec["image"]), cv2.IMREAD_GRAYSCALE)
    if image is None:
        raise SystemExit(f"cannot read the map image {spec['image']}")
    return spec, image


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", type=pathlib.Path)
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--width", type=int, default=640, help="output width [px]")
    args = parser.parse_args()

    spec, grey = load_map(args.dir)
    rows, cols = grey.shape
    scale = args.width / cols
    canvas = cv2.resize(grey, (args.width, round(rows * scale)), interpolation=cv2.INTER_AREA)
    canvas = cv2.cvtColor(canvas, cv2.COLOR_GRAY2BGR)
    res = float(spec["resolution"])
    ox, oy = float(spec["origin"][0]), float(spec["origin"][1])

    def px(x, y):  # map_server frame: origin = lower-left corner, image row 0 at the top.
        return (round((x - ox) / res * scale), round((rows - (y - oy) / res) * scale))

    graph = json.loads((args.dir / "route_graph.geojson").read_text())
    nodes = {}
    for f in graph["features"]:
        if f["geometry"]["type"] == "Point":
            nodes[f["properties"]["id"]] = f
    for f in graph["features"]:
        if f["geometry"]["type"] == "MultiLineString":
            for line in f["geometry"]["coordinates"]:
                for a, b in zip(line, line[1:]):
                    cv2.line(canvas, px(*a), px(*b), (60, 170, 60), 2, cv2.LINE_AA)
    for f in nodes.values():
        kind = f["properties"]["metadata"]["kind"]
        radius = {"room": 7, "door": 5, "via": 3}[kind]
        cv2.circle(canvas, px(*f["geometry"]["coordinates"]), radius, COLOURS[kind], -1, cv2.LINE_AA)
        if kind == "room":
            x, y = px(*f["geometry"]["coordinates"])
            label = str(f["properties"]["metadata"]["room"])
            cv2.putText(canvas, label, (x + 8, y - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 2)
            cv2.putText(canvas, label, (x + 8, y - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1)

    poses_file = args.dir / "goal_poses.yaml"
    if poses_file.exists():
        for goal in yaml.safe_load(poses_file.read_text()).get("goals") or []:
            p = goal["pose"]["pose"]["position"]
            yaw = float(goal["yaw"])
            tip = (p["x"] + 0.6 * math.cos(yaw), p["y"] + 0.6 * math.sin(yaw))
            cv2.arrowedLine(canvas, px(p["x"], p["y"]), px(*tip), (30, 30, 220), 2, cv2.LINE_AA,
                            tipLength=0.35)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(args.out), canvas, [cv2.IMWRITE_PNG_COMPRESSION, 9]):
        raise SystemExit(f"cannot write {args.out}")
    print(f"wrote {args.out} ({canvas.shape[1]}x{canvas.shape[0]})")


if __name__ == "__main__":
    main()
