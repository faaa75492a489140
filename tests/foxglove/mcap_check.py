#!/usr/bin/env python3
"""An MCAP written by `lcm_log.py LOG --mcap OUT --robot R`, read back with the `mcap` reader (and its
protobuf decoder) against the LCM log it came from, decoded with the build's lcm-gen -p types:

  - every LCM channel is a topic of the same name, with the schema `cdpr.<type>` (jsonschema), as many
    messages as the log has events on it, each at the event's time, each message's JSON the LCM
    message's fields (poses, tensions, every number equal, not close);
  - /scene (foxglove.SceneUpdate), /tf (foxglove.FrameTransforms), /free, /tensions: one per PLANT
    event; the platform box at the plant's pose (its centre P + R c, its quaternion R's), the
    translucent one at the setpoint's, each cable ending at its attachment and starting on its
    pulley at the C++-tested exit point, red exactly when the plant says slack, the label its
    tension; the /tf transforms the plant's pose; /free and /tensions the plant's numbers;
  - /events (foxglove.Log): one per EVENTS event, its text and name;
  - the file's summary statistics agree with the messages read.

  mcap_check.py MCAP LCM_LOG ROBOT TYPES_DIR SOURCE_DIR [--expect-slack]
Prints what it compared; exits 1 naming the first differences.
"""
import json
import os
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

mcap_path, log_path, robot_file, types_dir, top = sys.argv[1:6]
expect_slack = "--expect-slack" in sys.argv
sys.path.insert(0, os.path.join(top, "tools", "lcm"))
sys.path.insert(0, os.path.join(top, "tools", "foxglove"))
import lcm_log  # noqa: E402
from cdpr_foxglove import geometry as g  # noqa: E402
from cdpr_foxglove import lcm_json  # noqa: E402
from cdpr_foxglove.scene import SLACK  # noqa: E402

failures = []


def fail(text):
    if len(failures) < 20:
        print("FAIL:", text)
    failures.append(text)


def close(a, b, tol=1e-12):
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def read_log(types):
    events = []
    for _, utime, channel, data in lcm_log.read_events(log_path):
        cls = types.get(data[:8])
        if cls is None:
            fail(f"{channel}: a type the build does not know")
            continue
        events.append((utime, channel, cls.decode(data)))
    by_channel = {}
    for utime, channel, msg in events:
        by_channel.setdefault(channel, []).append((utime, msg))
    return events, by_channel


def read_mcap():
    raw, derived = {}, {}
    with open(mcap_path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {c.topic: (summary.schemas[c.schema_id].name, summary.schemas[c.schema_id].encoding,
                             c.message_encoding) for c in summary.channels.values()}
        stats = {summary.channels[cid].topic: n for cid, n in summary.statistics.channel_message_counts.items()}
        for schema, channel, message, decoded in reader.iter_decoded_messages(
                topics=["/scene", "/tf", "/events"]):
            derived.setdefault(channel.topic, []).append((message.log_time, decoded))
    with open(mcap_path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            if channel.message_encoding == "json":
                target = derived if channel.topic.startswith("/") else raw
                target.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    return raw, derived, schemas, stats


def check_channels(by_channel, raw, derived, schemas, stats):
    """Every LCM channel, its schema and count, every message equal; the derived topics' counts."""
    for channel, msgs in sorted(by_channel.items()):
        want = (lcm_json.type_name(msgs[0][1]), "jsonschema", "json")
        if schemas.get(channel) != want:
            fail(f"{channel}: schema {schemas.get(channel)}, not {want}")
        got = raw.get(channel, [])
        if len(got) != len(msgs):
            fail(f"{channel}: {len(got)} messages in the MCAP, {len(msgs)} in the log")
        for (utime, msg), (t, j) in zip(msgs, got):
            if t != utime * 1000:
                fail(f"{channel}: log time {t} ns, the event's {utime} us")
                break
            if j != lcm_json.to_json(msg):
                fail(f"{channel} at {utime} us: the JSON is not the message's fields")
                break
    extra = set(raw) - set(by_channel)
    if extra:
        fail(f"topics the log does not have: {sorted(extra)}")
    prefix = next(c[: -len("PLANT")] for c in by_channel if c.endswith("PLANT"))
    plants = by_channel[prefix + "PLANT"]
    for topic, schema in (("/scene", "foxglove.SceneUpdate"), ("/tf", "foxglove.FrameTransforms"),
                          ("/events", "foxglove.Log"), ("/free", "cdpr.free_coordinates"),
                          ("/tensions", "cdpr.tensions")):
        encoding = ("jsonschema", "json") if schema.startswith("cdpr.") else ("protobuf", "protobuf")
        if schemas.get(topic) != (schema, *encoding):
            fail(f"{topic}: schema {schemas.get(topic)}, not {(schema, *encoding)}")
    for topic in ("/scene", "/tf", "/free", "/tensions"):
        if len(derived.get(topic, [])) != len(plants):
            fail(f"{topic}: {len(derived.get(topic, []))} messages, {len(plants)} PLANT events")
    log_events = by_channel.get(prefix + "EVENTS", [])
    if len(derived.get("/events", [])) != len(log_events):
        fail(f"/events: {len(derived.get('/events', []))} logs, {len(log_events)} events")
    for (utime, e), (t, log) in zip(log_events, derived.get("/events", [])):
        if t != utime * 1000 or log.message != (e.text or e.name) or log.name != e.name:
            fail(f"/events at {utime} us: '{log.name}: {log.message}', the event '{e.name}: {e.text}'")
            break
    for topic, n in stats.items():
        read = len(raw.get(topic, derived.get(topic, [])))
        if n != read:
            fail(f"{topic}: the summary counts {n}, {read} read")
    return prefix, plants, log_events


def check_scene(robot, events, by_channel, derived, prefix):
    """The scene, per PLANT event, against the plant and the newest setpoint; returns the largest
    distance seen and the slack cable-samples."""
    plants = by_channel[prefix + "PLANT"]
    setpoints = by_channel[prefix + "SETPOINT"]
    centre, size = g.platform_box(robot)
    k_set = 0
    latest_setpoint = None
    worst = 0.0
    slack_seen = 0
    order = [(u, c, m) for u, c, m in events if c in (prefix + "PLANT", prefix + "SETPOINT")]
    k_plant = 0
    for utime, channel, msg in order:
        if channel.endswith("SETPOINT"):
            latest_setpoint = msg
            k_set += 1
            continue
        t, scene = derived["/scene"][k_plant]
        _, tf = derived["/tf"][k_plant]
        _, free = derived["/free"][k_plant]
        _, tens = derived["/tensions"][k_plant]
        k_plant += 1
        if t != utime * 1000:
            fail(f"/scene at {t} ns, its PLANT at {utime} us")
            break
        if [int(d.type) for d in scene.deletions] != [1] or scene.deletions[0].timestamp.ToNanoseconds() != t:
            fail(f"/scene at {t} ns does not first delete everything before it: {scene.deletions}")
            break
        ents = {e.id: e for e in scene.entities}
        pose = list(msg.pose)
        r = g.rotation(robot.angles, pose[3:6])
        q = g.quaternion(r)
        box = ents["platform"].cubes[0]
        want_c = g.add(tuple(pose[:3]), g.matmul(r, centre))
        got_c = (box.pose.position.x, box.pose.position.y, box.pose.position.z)
        got_q = (box.pose.orientation.x, box.pose.orientation.y, box.pose.orientation.z, box.pose.orientation.w)
        worst = max(worst, g.norm(g.sub(got_c, want_c)), max(abs(a - b) for a, b in zip(got_q, q)))
        if not all(close(a, b) for a, b in zip((box.size.x, box.size.y, box.size.z), size)):
            fail("the platform box's size is not the attachments'")
        meta = {kv.key: kv.value for kv in ents["platform"].metadata}
        if [float(v) for v in meta["pose"].split()] != pose:
            fail(f"platform pose metadata {meta['pose']} is not the plant's {pose}")
        if latest_setpoint is not None and latest_setpoint.state >= 2:
            pm = {kv.key: kv.value for kv in ents["platform_predicted"].metadata}
            if [float(v) for v in pm["pose"].split()] != list(latest_setpoint.pose):
                fail("platform_predicted is not at the newest setpoint's pose")
            if not ents["platform_predicted"].cubes[0].color.a < 1.0:
                fail("the predicted platform is not translucent")
        elif "platform_predicted" in ents:
            fail("a predicted platform before the controller has a pose")
        for i, c in enumerate(robot.cables):
            e = ents[f"cable/{c.name}"]
            pts = e.lines[0].points
            a = g.attachment_world(robot, pose, i)
            run = g.cable_run(robot, pose, i)
            worst = max(worst, g.norm(g.sub((pts[-1].x, pts[-1].y, pts[-1].z), a)),
                        g.norm(g.sub((pts[-2].x, pts[-2].y, pts[-2].z), run.b)),
                        g.norm(g.sub((pts[0].x, pts[0].y, pts[0].z), c.d)))
            slack = bool(list(msg.slack)[i]) or msg.tensions[i] <= 0
            col = e.lines[0].color
            red = (col.r, col.g, col.b) == SLACK
            if red != slack:
                fail(f"cable {c.name} at {utime} us: red {red}, slack {slack} (tension {msg.tensions[i]})")
            slack_seen += slack
            cm = {kv.key: kv.value for kv in e.metadata}
            if float(cm["tension_N"]) != msg.tensions[i] or tens["plant"][i] != msg.tensions[i]:
                fail(f"cable {c.name}: tension {cm['tension_N']} / {tens['plant'][i]}, the plant's {msg.tensions[i]}")
        tr = {x.child_frame_id: x for x in tf.transforms}["platform"]
        if (tr.translation.x, tr.translation.y, tr.translation.z) != tuple(pose[:3]):
            fail(f"/tf platform at {tr.translation}, the plant at {pose[:3]}")
        for name, value in free["plant"].items():
            if value != pose[["x", "y", "z", "e1", "e2", "e3"].index(name)]:
                fail(f"/free.plant.{name} {value} is not the plant's")
    if k_plant != len(plants) or k_set != len(setpoints):
        fail("not every PLANT and SETPOINT event was compared")
    return worst, slack_seen


def main():
    types = lcm_log.load_types(types_dir)
    robot = g.load_robot(robot_file, os.environ.get("CDPR_CLI"))
    events, by_channel = read_log(types)
    raw, derived, schemas, stats = read_mcap()
    prefix, plants, log_events = check_channels(by_channel, raw, derived, schemas, stats)
    worst, slack_seen = check_scene(robot, events, by_channel, derived, prefix)
    if worst > 1e-9:
        fail(f"the scene is {worst:.2e} m (or in a quaternion component) from the plant's pose")
    if expect_slack and slack_seen == 0:
        fail("no slack cable in a log whose plant went slack")
    total = sum(len(v) for v in raw.values())
    print(f"  {len(by_channel)} LCM channels, {total} messages: schemas, counts, times and every field equal; "
          f"{len(plants)} scene updates at the plant's pose within {worst:.1e}, {len(log_events)} events as logs, "
          f"{slack_seen} slack cable-samples red")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
