#!/usr/bin/env python3
"""Issue 6's group-cost scenes: variants of one display list (JSON) that isolate what a
transparency group costs.

    group_cost.py IN.json OUT_DIR [SIZE]

writes OUT_DIR/<variant>.json for each variant:
  flat       the list as it is
  bounds     every run of SIZE paints followed by a fill of the run's bounding box at alpha
             0.01: the same page with each group's bounds rendered once more (the yardstick)
  opacity    every run of SIZE paints in an isolated group at opacity 0.9
  multiply   every run in an isolated Multiply group
  knockout   every run in a knockout group, painting at opacity 0.9
  nonisolated every run in a non-isolated Multiply group

SIZE (default 1): the paints a group holds. A group of one paint is drawn as that paint with
the group's mode and opacity (the planner folds it); with more, it takes a layer. Runs stop
at anything that is not a paint, so a group never spans a clip or another group.

Bounds are the control-point boxes of the paths (M, L, C, Q, Z commands) through the command's
transform, widened by half the stroke width for strokes.
"""
import copy
import json
import os
import re
import sys

NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def path_box(text):
    values = [float(v) for v in NUMBER.findall(text)]
    xs, ys = values[0::2], values[1::2]
    return min(xs), min(ys), max(xs), max(ys)


def transformed_box(box, m):
    a, b, c, d, e, f = m
    x0, y0, x1, y1 = box
    corners = [(a * x + c * y + e, b * x + d * y + f) for x in (x0, x1) for y in (y0, y1)]
    return (min(p[0] for p in corners), min(p[1] for p in corners),
            max(p[0] for p in corners), max(p[1] for p in corners))


def command_box(doc, command):
    box = path_box(doc["paths"][command["path"]])
    if command["op"] == "strokePath":
        width = doc["strokes"][command["stroke"]].get("width", 1.0)
        box = (box[0] - width, box[1] - width, box[2] + width, box[3] + width)
    transforms = [[1, 0, 0, 1, 0, 0]] + doc.get("transforms", [])
    return transformed_box(box, transforms[command.get("transform", 0)])


def painting(command):
    return command["op"] in ("fillPath", "strokePath")


def runs(doc, size):
    """The commands in order, with each run of up to `size` consecutive paints as one list."""
    out, run = [], []
    for command in doc["commands"]:
        if painting(command):
            run.append(command)
            if len(run) == size:
                out.append(run)
                run = []
            continue
        if run:
            out.append(run)
            run = []
        out.append(command)
    if run:
        out.append(run)
    return out


def union(boxes):
    return (min(b[0] for b in boxes), min(b[1] for b in boxes),
            max(b[2] for b in boxes), max(b[3] for b in boxes))


def with_bounds(doc, size):
    out = copy.deepcopy(doc)
    out["floats"].append(0.0)  # a gray, any: alpha 0.01 keeps the cost and not the look
    out["paints"].append({"kind": "solid", "space": 0, "alpha": 0.01,
                          "firstComponent": len(out["floats"]) - 1})
    paint = len(out["paints"]) - 1
    commands = []
    for item in runs(doc, size):
        if not isinstance(item, list):
            commands.append(item)
            continue
        commands.extend(item)
        x0, y0, x1, y1 = union([command_box(doc, c) for c in item])
        out["paths"].append(f"M {x0} {y0} L {x1} {y0} L {x1} {y1} L {x0} {y1} Z")
        commands.append({"op": "fillPath", "path": len(out["paths"]) - 1, "paint": paint})
    out["commands"] = commands
    return out


def with_groups(doc, size, group, paint_alpha=None):
    out = copy.deepcopy(doc)
    out["groups"] = []
    if paint_alpha is not None:
        for paint in out["paints"]:
            paint["alpha"] = paint.get("alpha", 1.0) * paint_alpha
    commands = []
    for item in runs(doc, size):
        if not isinstance(item, list):
            commands.append(item)
            continue
        g = dict(group)
        g["bounds"] = list(union([command_box(doc, c) for c in item]))
        out["groups"].append(g)
        commands.append({"op": "beginGroup", "group": len(out["groups"]) - 1})
        commands.extend(item)
        commands.append({"op": "endGroup"})
    out["commands"] = commands
    return out


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    doc = json.load(open(sys.argv[1]))
    size = int(sys.argv[3]) if len(sys.argv) == 4 else 1
    if size < 1:
        sys.exit("SIZE must be at least 1")
    os.makedirs(sys.argv[2], exist_ok=True)
    variants = {
        "flat": doc,
        "bounds": with_bounds(doc, size),
        "opacity": with_groups(doc, size, {"isolated": True, "opacity": 0.9}),
        "multiply": with_groups(doc, size, {"isolated": True, "blend": "multiply"}),
        "knockout": with_groups(doc, size, {"knockout": True}, paint_alpha=0.9),
        "nonisolated": with_groups(doc, size, {"isolated": False, "blend": "multiply"}),
    }
    for name, variant in variants.items():
        with open(os.path.join(sys.argv[2], name + ".json"), "w") as f:
            json.dump(variant, f)


if __name__ == "__main__":
    main()
