"""The Foxglove layout: the 3D scene, the free coordinates (plant and prediction), the tensions and
the event log, built with the SDK's typed layout model (foxglove.layouts) so that only fields
Foxglove knows are written.

  python -m cdpr_foxglove.layout --robot R --out LAYOUT.json [--controlled x y z e3]

tools/foxglove/cdpr-layout.json is this for the main job's robot (targets/robots/unibo-4cable.yaml);
tests/foxglove/mcap_test.sh checks that the file is what this writes, and that every topic it plots
is in the main job's MCAP. The topics are the prefix-free ones (/scene, /free, /tensions, /events),
so one layout serves cdpr-sim and the winch PC.
"""
import argparse
import json
import os
import sys

import foxglove.layouts as fl

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from cdpr_foxglove import geometry as g  # noqa: E402
from cdpr_foxglove.scene import COORDINATES, free_coordinates  # noqa: E402

_COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"]


def _three_d(robot):
    ds = [c.d for c in robot.cables]
    centre = tuple(sum(d[k] for d in ds) / len(ds) for k in range(3))
    span = max(g.norm(g.sub(d, centre)) for d in ds)
    # Foxglove orbits the camera about targetOffset in the followed frame (world here): the pulleys' centre.
    camera = fl.ThreeDeeCameraState(perspective=True, distance=round(3.0 * span, 3), phi=60.0, theta_offset=-30.0,
                                    target=(0.0, 0.0, 0.0), target_offset=tuple(round(c, 3) for c in centre),
                                    target_orientation=(0.0, 0.0, 0.0, 1.0), fovy=45.0, near=0.01, far=5000.0)
    config = fl.ThreeDeeConfig(fixed_frame="world", follow_tf="world", follow_mode="follow-none", camera_state=camera,
                               topics={"/scene": fl.BaseRendererSceneUpdateTopicSettings(visible=True)})
    return fl.ThreeDeePanel(title="robot (measured solid, predicted translucent, goal green)", config=config)


def _free_plot(robot, controlled):
    series = []
    for j, k in enumerate(free_coordinates(robot.n, controlled)):
        name = COORDINATES[k]
        series.append(fl.PlotSeries(value=f"/free.plant.{name}", label=f"{name} plant", color=_COLOURS[j % 6]))
        series.append(fl.PlotSeries(value=f"/free.predicted.{name}", label=f"{name} predicted",
                                    color=_COLOURS[j % 6], line_style="dashed"))
    return fl.PlotPanel(title="free coordinates: plant (solid) and predicted (dashed)",
                        config=fl.PlotConfig(paths=series, show_legend=True))


def _tension_plot(robot):
    series = [fl.PlotSeries(value=f"/tensions.plant[{i}]", label=f"cable {c.name}", color=_COLOURS[i % 6])
              for i, c in enumerate(robot.cables)]
    return fl.PlotPanel(title="cable tensions in the plant (N)", config=fl.PlotConfig(paths=series, show_legend=True))


def layout(robot, controlled=None):
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=_three_d(robot)),
        fl.SplitItem(proportion=2, content=fl.SplitContainer(direction="column", items=[
            fl.SplitItem(proportion=1, content=_free_plot(robot, controlled)),
            fl.SplitItem(proportion=1, content=_tension_plot(robot)),
            fl.SplitItem(proportion=1, content=fl.LogPanel(title="events", config=fl.LogConfig(topic_to_render="/events"))),
        ])),
    ]))


def layout_json(robot, controlled=None):
    """The layout as indented JSON (a file a person can read and diff)."""
    return json.dumps(json.loads(layout(robot, controlled).to_json()), indent=2) + "\n"


def main():
    ap = argparse.ArgumentParser(description="write the Foxglove layout for a robot")
    ap.add_argument("--robot", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--controlled", nargs="+")
    ap.add_argument("--cdpr", help="the cdpr CLI (default: the build's)")
    a = ap.parse_args()
    try:
        robot = g.load_robot(a.robot, a.cdpr)
    except g.RobotError as e:
        sys.exit(f"error: {e}")
    with open(a.out, "w") as f:
        f.write(layout_json(robot, a.controlled))
    print(f"layout for {robot.name} written to {a.out}")


if __name__ == "__main__":
    main()
