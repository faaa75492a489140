#!/usr/bin/env python3
"""Reads any LCM log of the cdpr types: the programs' own --log files and lcm-logger's.

  lcm_log.py LOG --csv DIR            one CSV per channel (DIR/<CHANNEL>.csv), a header row, time first
  lcm_log.py LOG --plot PNG [--title]  the free coordinates and the tensions of the PLANT channel
  lcm_log.py LOG --summary             channels, message counts, rates, the time span
  lcm_log.py LOG --mcap OUT --robot R  an MCAP file for Foxglove: every channel, and the robot in 3D
                                       (tools/lcm/mcap_export.py; docs/foxglove.md)
  lcm_log.py LOG --summary --controller PUB   and each signed message checked against the controller's
                                       identity (its FILE.pub, or ed25519:HEX): signed, unsigned, forged
  lcm_log.py --laws PNG LOG:LABEL ...  the analogue of the paper's Fig. 7: one row per log (a law), the
                                       plant's free coordinates and its tensions (the minimum marked)

The log format (LCM's): per event a 28-byte big-endian header (sync word 0xEDA1DA01, event number,
timestamp in microseconds, channel length, data length), the channel name, the data; the data starts
with its type's 8-byte fingerprint. The message classes are those lcm-gen -p made from
host/lcm/types (--types DIR, default: the build's, or $CDPR_LCM_PYTHON): they need only `struct`.
Arrays of the cdpr types are written as one column per element (pose_0 .. pose_5); strings quoted.
"""
import argparse
import csv
import importlib
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdpr_signed  # noqa: E402  (beside this file)

SYNC = 0xEDA1DA01
HEADER = struct.Struct(">IqqII")  # sync, event number, utime, channel length, data length


def find_types_dir(explicit):
    if explicit:
        return explicit
    env = os.environ.get("CDPR_LCM_PYTHON")
    if env:
        return env
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.join(here, "..", "..", "build", "host", "lcm", "gen", "python")


def load_types(types_dir):
    """The cdpr message classes by fingerprint."""
    sys.path.insert(0, types_dir)
    try:
        package = importlib.import_module("cdpr")
    except ImportError as e:
        sys.exit(f"error: no generated Python types in {types_dir} ({e}); build first, or give --types")
    by_fingerprint = {}
    for name in dir(package):
        cls = getattr(package, name)
        if isinstance(cls, type) and hasattr(cls, "_get_packed_fingerprint"):
            by_fingerprint[cls._get_packed_fingerprint()] = cls
    return by_fingerprint


def read_events(path):
    """(event number, utime, channel, data) for every event, in order. A torn last event (a writer
    killed mid-write, a full disk) is named with its number and byte offset: every event before it
    is whole."""
    with open(path, "rb") as f:
        blob = f.read()
    at = 0
    count = 0
    while at < len(blob):
        start = at
        if at + HEADER.size > len(blob):
            raise ValueError(f"{path}: the last event (the {count + 1}th, at byte {start}) is truncated: "
                             f"{len(blob) - start} bytes of its {HEADER.size}-byte header")
        sync, number, utime, channel_len, data_len = HEADER.unpack_from(blob, at)
        if sync != SYNC:
            raise ValueError(f"{path}: no LCM sync word at byte {at} (not an LCM log, or truncated)")
        at += HEADER.size
        end = at + channel_len + data_len
        if end > len(blob):
            raise ValueError(f"{path}: the last event (number {number}, at byte {start}) is truncated: "
                             f"{len(blob) - start} of its {end - start} bytes")
        channel = blob[at:at + channel_len].decode("utf-8")
        at += channel_len
        data = blob[at:at + data_len]
        at += data_len
        count += 1
        yield number, utime, channel, data


def fields(msg):
    """The message's fields as (column, value) pairs, arrays flattened."""
    out = []
    for name in msg.__slots__:
        value = getattr(msg, name)
        if isinstance(value, map):  # lcm-gen's Python decodes boolean arrays as map objects
            value = list(value)
            setattr(msg, name, value)
        if isinstance(value, (list, tuple)):
            for k, v in enumerate(value):
                out.append((f"{name}_{k}", v))
        elif isinstance(value, bytes):  # a byte array (a key, a signature): hex, never raw bytes in a cell
            out.append((name, value.hex()))
        else:
            out.append((name, value))
    return out


def decode(types, data):
    cls = types.get(data[:8])
    return cls.decode(data) if cls else None


def to_csv(path, types, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    writers, files, counts = {}, {}, {}
    try:
        for _, utime, channel, data in read_events(path):
            msg = decode(types, data)
            if msg is None:
                continue  # a type this tool does not know (another program's channel)
            row = fields(msg)
            if channel not in writers:
                f = open(os.path.join(out_dir, f"{channel}.csv"), "w", newline="")
                files[channel] = f
                writers[channel] = csv.writer(f)
                writers[channel].writerow(["t"] + [name for name, _ in row])
                counts[channel] = 0
            writers[channel].writerow([f"{utime * 1e-6:.6f}"] + [v for _, v in row])
            counts[channel] += 1
    finally:
        for f in files.values():
            f.close()
    return counts


def summary(path, types, controller=None):
    stats = {}
    tally = cdpr_signed.Tally(controller) if controller else None
    for _, utime, channel, data in read_events(path):
        cls = types.get(data[:8])
        if tally and cdpr_signed.is_signed(cls):
            tally.add(channel, data)
        s = stats.setdefault(channel, [0, utime, utime, cls.__name__ if cls else "?"])
        s[0] += 1
        s[1] = min(s[1], utime)
        s[2] = max(s[2], utime)
    for channel, (count, first, last, type_name) in sorted(stats.items()):
        span = (last - first) * 1e-6
        rate = (count - 1) / span if span > 0 else 0.0
        print(f"{channel:24s} {type_name:12s} {count:7d} messages  {first * 1e-6:9.3f}-{last * 1e-6:9.3f} s  {rate:8.1f} Hz")
    for line in tally.lines() if tally else []:
        print(line)
    return stats


def plot(path, types, png, title, free_names):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, pose, tensions, slack = [], [], [], []
    starts, ends = [], []
    for _, utime, channel, data in read_events(path):
        msg = decode(types, data)
        if channel.endswith("PLANT") and msg is not None:
            t.append(utime * 1e-6)
            pose.append(list(msg.pose))
            tensions.append(list(msg.tensions[: msg.n]))
            slack.append(list(msg.slack)[: msg.n])
        elif channel.endswith("EVENTS") and msg is not None:
            if msg.name == "move started":
                starts.append(utime * 1e-6)
            elif msg.name == "move complete":
                ends.append(utime * 1e-6)
    if not t:
        sys.exit(f"error: {path} has no PLANT channel (a simulation's log is needed for this plot)")
    index = {"x": 0, "y": 1, "z": 2, "e1": 3, "e2": 4, "e3": 5}
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for name in free_names:
        k = index[name]
        unit = "rad" if k >= 3 else "m"
        top.plot(t, [p[k] for p in pose], label=f"{name} ({unit})")
    for s in starts:
        top.axvline(s, color="green", linestyle=":", linewidth=1)
    for e in ends:
        top.axvline(e, color="black", linestyle="--", linewidth=1)
    top.set_ylabel("free coordinates of the plant")
    top.legend(loc="best")
    top.grid(True, alpha=0.3)
    n = len(tensions[0])
    for i in range(n):
        bottom.plot(t, [x[i] for x in tensions], label=f"cable {i + 1}")
    bottom.axhline(0.0, color="red", linewidth=0.8)
    for e in ends:
        bottom.axvline(e, color="black", linestyle="--", linewidth=1)
    bottom.set_xlabel("t [s] (dotted: move started; dashed: arrival)")
    bottom.set_ylabel("tension in the plant [N]")
    bottom.legend(loc="best", ncol=n)
    bottom.grid(True, alpha=0.3)
    fig.suptitle(title or os.path.basename(path))
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    return len(t)


def plant_series(path, types):
    """(t, pose rows, tension rows, arrival times) of a simulation log's PLANT and EVENTS channels."""
    t, pose, tensions, arrivals = [], [], [], []
    for _, utime, channel, data in read_events(path):
        msg = decode(types, data)
        if msg is None:
            continue
        if channel.endswith("PLANT"):
            t.append(utime * 1e-6)
            pose.append(list(msg.pose))
            tensions.append(list(msg.tensions)[: msg.n])
        elif channel.endswith("EVENTS") and msg.name == "move complete":
            arrivals.append(utime * 1e-6)
    return t, pose, tensions, arrivals


def plot_laws(png, logs, types, free_names, min_tension, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    index = {"x": 0, "y": 1, "z": 2, "e1": 3, "e2": 4, "e3": 5}
    fig, axes = plt.subplots(len(logs), 2, figsize=(13, 3.2 * len(logs)), sharex=True, squeeze=False)
    for row, spec in enumerate(logs):
        path, _, label = spec.partition(":")
        t, pose, tensions, arrivals = plant_series(path, types)
        if not t:
            sys.exit(f"error: {path} has no PLANT channel (a simulation's log is needed)")
        left, right = axes[row]
        for name in free_names:
            k = index[name]
            left.plot(t, [p[k] for p in pose], label=f"{name} [{'rad' if k >= 3 else 'm'}]")
        right.axhline(min_tension, color="red", linestyle="--", linewidth=1, label=f"minimum {min_tension:g} N")
        for i in range(len(tensions[0])):
            right.plot(t, [x[i] for x in tensions], label=f"cable {i + 1}", linewidth=1)
        for a in arrivals:
            left.axvline(a, color="black", linestyle=":", linewidth=1)
            right.axvline(a, color="black", linestyle=":", linewidth=1)
        left.set_ylabel(label or os.path.basename(path))
        left.grid(True, alpha=0.3)
        right.grid(True, alpha=0.3)
        left.legend(loc="upper right", fontsize=8)
        right.legend(loc="upper right", fontsize=7, ncol=3)
        if row == 0:
            left.set_title("free coordinates of the plant (dotted: arrival)")
            right.set_title("cable tensions in the plant [N]")
    axes[-1][0].set_xlabel("t [s]")
    axes[-1][1].set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png, dpi=100)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log", nargs="?")
    ap.add_argument("--laws", nargs="+", metavar=("PNG", "LOG:LABEL"), help="Fig. 7 analogue from several logs")
    ap.add_argument("--min-tension", type=float, default=1.0, help="the line drawn on the tensions (N)")
    ap.add_argument("--types", help="directory of the generated Python types (package cdpr)")
    ap.add_argument("--csv", metavar="DIR", help="write one CSV per channel into DIR")
    ap.add_argument("--plot", metavar="PNG", help="plot the PLANT channel's free coordinates and tensions")
    ap.add_argument("--free", nargs="+", default=["e1", "e2"], help="free coordinates to plot (default e1 e2)")
    ap.add_argument("--title", default="")
    ap.add_argument("--summary", action="store_true")
    ap.add_argument("--mcap", metavar="OUT", help="write an MCAP file for Foxglove (needs --robot)")
    ap.add_argument("--robot", help="--mcap: the robot file the program ran (draws the frame, pulleys, cables)")
    ap.add_argument("--overwrite", action="store_true", help="--mcap: replace an existing OUT")
    ap.add_argument("--controller", help="check signatures against this identity (FILE.pub or ed25519:HEX)")
    args = ap.parse_args()
    if args.mcap:
        import mcap_export
        mcap_export.ensure_sdk()
    types = load_types(find_types_dir(args.types))
    if args.laws:
        if len(args.laws) < 2:
            sys.exit("error: --laws PNG LOG:LABEL [LOG:LABEL ...]")
        try:
            plot_laws(args.laws[0], args.laws[1:], types, args.free, args.min_tension, args.title)
        except (OSError, ValueError) as e:
            sys.exit(f"error: {e}")
        print(f"plot of {len(args.laws) - 1} runs written to {args.laws[0]}")
        return
    if not args.log:
        sys.exit("error: give a LOG (or --laws)")
    if not (args.csv or args.plot or args.summary or args.mcap):
        args.summary = True
    if args.mcap and not args.robot:
        sys.exit("error: --mcap needs --robot FILE (the robot the program ran)")
    try:
        controller = cdpr_signed.load_public_identity(args.controller) if args.controller else None
        if args.summary:
            summary(args.log, types, controller)
        if args.csv:
            counts = to_csv(args.log, types, args.csv)
            print(f"{sum(counts.values())} messages into {len(counts)} CSV files in {args.csv}")
        if args.plot:
            samples = plot(args.log, types, args.plot, args.title, args.free)
            print(f"plot of {samples} plant samples written to {args.plot}")
        if args.mcap:
            counts = mcap_export.export(args.log, args.mcap, args.robot, types, read_events, args.overwrite)
            print(f"{sum(counts.values())} messages on {len(counts)} topics written to {args.mcap} "
                  f"({counts.get('/scene', 0)} scene updates)")
    except (OSError, ValueError) as e:
        sys.exit(f"error: {e}")


if __name__ == "__main__":
    main()
