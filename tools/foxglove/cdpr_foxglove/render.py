"""A picture of what Foxglove shows of an MCAP with the layout, drawn with matplotlib from the file's
own messages (Foxglove itself cannot run where the project is built: this is the comparison picture
of docs/foxglove.md, not a screenshot of Foxglove).

  python -m cdpr_foxglove.render MCAP --out PNG [--at S]

Left, the /scene update at S seconds after the file's first message (default: where the plant's
free coordinates are farthest from their prediction): every line, box and sphere primitive as the
file holds it, in the world frame. Right, the layout's plots (/free, /tensions) and the /events log.
"""
import argparse
import json
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


def read(path):
    """(scenes, free, tensions, events): scenes as [(t_ns, SceneUpdate)], the others as lists of
    (t_ns, decoded JSON or Log)."""
    scenes, free, tensions, events = [], [], [], []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(
                topics=["/scene", "/events"]):
            (scenes if channel.topic == "/scene" else events).append((message.log_time, decoded))
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(topics=["/free", "/tensions"]):
            (free if channel.topic == "/free" else tensions).append((message.log_time, json.loads(message.data)))
    return scenes, free, tensions, events


def _rgba(c):
    return (c.r, c.g, c.b, c.a)


def _rotate(q, v):
    x, y, z, w = q.x, q.y, q.z, q.w
    tx, ty, tz = 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + y * tz - z * ty, v[1] + w * ty + z * tx - x * tz, v[2] + w * tz + x * ty - y * tx)


def _cube_faces(cube):
    p, q, s = cube.pose.position, cube.pose.orientation, cube.size
    corners = []
    for k in range(8):
        local = ((s.x if k & 1 else -s.x) / 2, (s.y if k & 2 else -s.y) / 2, (s.z if k & 4 else -s.z) / 2)
        r = _rotate(q, local)
        corners.append((p.x + r[0], p.y + r[1], p.z + r[2]))
    faces = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    return [[corners[i] for i in f] for f in faces]


def _line_segments(line):
    pts = [(p.x, p.y, p.z) for p in line.points]
    kind = int(line.type)  # 0 strip, 1 loop, 2 list (foxglove.LinePrimitive.Type)
    if kind == 2:
        return [(pts[i], pts[i + 1]) for i in range(0, len(pts) - 1, 2)]
    segs = [(pts[i], pts[i + 1]) for i in range(len(pts) - 1)]
    if kind == 1 and len(pts) > 2:
        segs.append((pts[-1], pts[0]))
    return segs


def draw_scene(ax, update):
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection
    for e in update.entities:
        for line in e.lines:
            width = line.thickness if line.scale_invariant else max(1.0, line.thickness * 150)
            ax.add_collection3d(Line3DCollection(_line_segments(line), colors=[_rgba(line.color)], linewidths=width))
        for cube in e.cubes:
            ax.add_collection3d(Poly3DCollection(_cube_faces(cube), facecolors=[_rgba(cube.color)],
                                                 edgecolors=[(0, 0, 0, min(1.0, cube.color.a + 0.2))], linewidths=0.5))
        for s in e.spheres:
            ax.scatter([s.pose.position.x], [s.pose.position.y], [s.pose.position.z], color=[_rgba(s.color)],
                       s=max(4.0, 400 * s.size.x))
        for t in e.texts:
            ax.text(t.pose.position.x, t.pose.position.y, t.pose.position.z, t.text, color=_rgba(t.color), fontsize=8)


def _equal_axes(ax, update):
    pts = [(p.x, p.y, p.z) for e in update.entities for line in e.lines for p in line.points]
    lo = [min(p[k] for p in pts) for k in range(3)]
    hi = [max(p[k] for p in pts) for k in range(3)]
    half = max(h - l for l, h in zip(lo, hi)) / 2
    for k, setter in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
        mid = (lo[k] + hi[k]) / 2
        setter(mid - half, mid + half)
    ax.set_box_aspect((1, 1, 1))


def pick(scenes, free, at):
    """The scene at `at` seconds from the first, or where plant and prediction differ most."""
    t0 = scenes[0][0]
    if at is not None:
        return min(scenes, key=lambda s: abs(s[0] - t0 - at * 1e9))
    best, worst = scenes[len(scenes) // 2][0], -1.0
    for t, f in free:
        d = max((abs(f["plant"][k] - f["predicted"][k]) for k in f["names"]
                 if k in f["plant"] and k in f["predicted"]), default=0.0)
        if d > worst:
            best, worst = t, d
    return min(scenes, key=lambda s: abs(s[0] - best))


def render(path, png, at=None, title=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenes, free, tensions, events = read(path)
    if not scenes:
        raise ValueError(f"{path} has no /scene messages")
    t_ns, update = pick(scenes, free, at)
    t0 = scenes[0][0]
    fig = plt.figure(figsize=(15, 8))
    ax = fig.add_axes([0.0, 0.02, 0.58, 0.92], projection="3d")
    draw_scene(ax, update)
    _equal_axes(ax, update)
    ax.view_init(elev=25, azim=-60)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"/scene at t = {(t_ns - t0) * 1e-9:.2f} s (solid: plant; translucent: predicted; green: goal)")
    right = [fig.add_axes([0.64, 0.69, 0.34, 0.25]), fig.add_axes([0.64, 0.37, 0.34, 0.25])]
    ts = [(t - t0) * 1e-9 for t, _ in free]
    names = free[0][1]["names"] if free else []
    for j, k in enumerate(names):
        colour = f"C{j}"
        right[0].plot(ts, [f["plant"].get(k) for _, f in free], color=colour, label=f"{k} plant")
        right[0].plot(ts, [f["predicted"].get(k) for _, f in free], color=colour, linestyle="--", label=f"{k} predicted")
    right[0].set_title("free coordinates: plant (solid) and predicted (dashed)", fontsize=9)
    tt = [(t - t0) * 1e-9 for t, _ in tensions]
    if tensions:
        for i, name in enumerate(tensions[0][1]["cables"]):
            right[1].plot(tt, [x["plant"][i] if x["plant"] else None for _, x in tensions], label=f"cable {name}")
    right[1].set_title("cable tensions in the plant (N)", fontsize=9)
    for a in right:
        a.axvline((t_ns - t0) * 1e-9, color="black", linewidth=0.8)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, ncol=2, loc="upper right")
    log = fig.add_axes([0.64, 0.02, 0.34, 0.28])
    log.axis("off")
    log.set_title("/events", fontsize=9, loc="left")
    lines = [f"{(t - t0) * 1e-9:7.3f} s  {e.name}: {e.message}"[:90] for t, e in events][-12:]
    log.text(0.0, 1.0, "\n".join(lines), va="top", family="monospace", fontsize=7)
    if title:
        fig.suptitle(title)
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return (t_ns - t0) * 1e-9


def main():
    ap = argparse.ArgumentParser(description="draw an MCAP's scene and plots as the layout shows them")
    ap.add_argument("mcap")
    ap.add_argument("--out", required=True)
    ap.add_argument("--at", type=float, help="seconds after the first scene (default: the largest plant-prediction gap)")
    ap.add_argument("--title")
    a = ap.parse_args()
    try:
        t = render(a.mcap, a.out, a.at, a.title)
    except (OSError, ValueError) as e:
        sys.exit(f"error: {e}")
    print(f"scene at {t:.2f} s and the layout's plots drawn to {a.out}")


if __name__ == "__main__":
    main()
