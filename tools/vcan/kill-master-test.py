#!/usr/bin/env python3
"""The master killed mid-move (issue 20): winch-controller drives the robot's simulated CiA 402
drives (cdpr-drives, another process) on a real vcan0; it is sent SIGKILL while the winches move.
Every drive must then stop on its own, with the reaction the master configured at bring-up
(0x605E fault reaction / 0x605A quick stop option on the ramp 0x6085), starting within its consumer
time of the master's heartbeat (0x1016) after the master's last frame on the bus.

What is checked, from two witnesses nobody here wrote the clock of:
  - candump's capture (can-utils, kernel timestamps): the master's last frame, each drive's first
    EMCY after it (0x80 + node), and the three SDO writes of the reaction (0x605A, 0x605E, 0x6085);
  - cdpr-drives' own line per drive: the speed it was at, how long and how far it took to stop,
    against v/a and v^2/2a of its ramp.
Run it through tools/vcan/run-in-vm.sh (natively where the kernel has SocketCAN, else in a VM).

Usage: kill-master-test.py --drives BIN --controller BIN --robot FILE --work DIR --from POSE --to POSE
Exit 0 pass, 1 fail.
"""
import argparse
import csv
import os
import re
import signal
import subprocess
import sys
import time

WHERE = os.environ.get("CDPR_INTEROP_WHERE", "natively")
MASTER_NODE = 0x7F
CONSUMER_MS = 200.0  # the drives' consumer time of the master's heartbeat (MasterConfig default)
failures = []
ATTEMPTS = 3
NOT_OPERATIONAL = 3  # run_once's answer when the master was not operational at the kill


def check(ok, what):
    print(f"  {'ok  ' if ok else 'FAIL'} {what}")
    if not ok:
        failures.append(what)


def wait_for(predicate, timeout, step=0.05):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(step)
    return predicate()


def moving_rows(csv_path, cables):
    """The CSV rows once the targets have changed from the first row's (the move has begun)."""
    if not os.path.exists(csv_path):
        return 0
    with open(csv_path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if all(r.get(f"target_counts_{c}", "nan") not in ("", "nan") for c in cables)]
    if not rows:
        return 0
    first = [int(float(rows[0][f"target_counts_{c}"])) for c in cables]
    return sum(1 for r in rows if any(abs(int(float(r[f"target_counts_{c}"])) - v) > 50 for c, v in zip(cables, first)))


def read_capture(path):
    frames = []
    for line in open(path):
        parts = line.split()
        if len(parts) != 3 or "#" not in parts[2]:
            continue
        ident, data = parts[2].split("#", 1)
        frames.append((float(parts[0].strip("()")), int(ident, 16), bytes.fromhex(data)))
    return frames


def from_master(ident, nodes):
    # SYNC, NMT, the master's heartbeat, RPDOs 1-4 and SDO requests to the drives.
    if ident in (0x080, 0x000, 0x700 + MASTER_NODE):
        return True
    return any(ident in (0x200 + n, 0x300 + n, 0x400 + n, 0x500 + n, 0x600 + n) for n in nodes)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--drives", required=True)
    p.add_argument("--controller", required=True)
    p.add_argument("--robot", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--from", dest="from_pose", nargs=6, required=True)
    p.add_argument("--to", dest="to_pose", nargs=6, required=True)
    # 20 Hz and drives every 500 us: what a TCG VM on a loaded 2-core host keeps up with (at 100 Hz
    # the master faulted on missed TPDOs before the kill: 3 periods are 30 ms, the VM stalls longer).
    p.add_argument("--rate", type=float, default=20.0)
    p.add_argument("--tick-us", type=float, default=500.0)
    # The quick-stop ramp 0x6085 follows the winch limit: at 10 m/s^2 the slow move stops in ~4 ms,
    # which a few ms of stall of the drives' process doubles; at 0.5 m/s^2 it takes ~100 ms.
    p.add_argument("--max-cable-accel", type=float, default=0.5)
    p.add_argument("--T", type=float, default=4.0)
    args = p.parse_args()
    # The kill needs the master operational mid-move. A TCG VM on a loaded host can stall the
    # processes for long enough that the master faults by itself first (missed TPDOs, following
    # error): that attempt tests nothing and is run again, up to ATTEMPTS times.
    for attempt in range(1, ATTEMPTS + 1):
        failures.clear()
        rc = run_once(args)
        if rc != NOT_OPERATIONAL:
            return rc
        print(f"kill master: attempt {attempt} of {ATTEMPTS}: the master faulted by itself before the kill")
    print(f"kill master: FAIL (the master never stayed operational until the kill, {WHERE})")
    return 1


def run_once(args):
    print(f"kill master: winch-controller SIGKILLed mid-move, cdpr-drives on vcan0, {WHERE}")
    os.makedirs(args.work, exist_ok=True)
    capture_path = os.path.join(args.work, "kill-capture.log")
    csv_path = os.path.join(args.work, "kill-controller.csv")
    for f in (capture_path, csv_path):
        if os.path.exists(f):
            os.remove(f)
    with open(capture_path, "w") as capture_file:
        candump = subprocess.Popen(["candump", "-L", "vcan0"], stdout=capture_file)
        time.sleep(0.5)
        drives_out = open(os.path.join(args.work, "kill-drives.out"), "w+")
        drives = subprocess.Popen([args.drives, "--robot", args.robot, "--can", "vcan0", "--from", *args.from_pose,
                                   "--tick-us", f"{args.tick_us:g}"],
                                  stdout=drives_out, stderr=subprocess.STDOUT)
        started = wait_for(lambda: "simulated CiA 402 drives" in open(drives_out.name).read(), 20)
        check(started, "cdpr-drives is up")
        text = open(drives_out.name).read()
        nodes = [int(n) for n in re.search(r"\(nodes ([0-9,]+)\)", text).group(1).split(",")] if started else []
        # The cable names, for the CSV's columns, in the robot file's order.
        cables = [c.strip("\"'") for c in re.findall(r"^\s*-\s*name:\s*(\S+)", open(args.robot).read(), re.M)][: len(nodes)]
        ctl_out = open(os.path.join(args.work, "kill-controller.out"), "w+")
        ctl = subprocess.Popen([args.controller, "--robot", args.robot, "--can", "vcan0", "--rate", f"{args.rate:g}",
                                "--from", *args.from_pose, "--to", *args.to_pose, "--T", f"{args.T:g}", "--no-lcm",
                                "--no-realtime", "--enable-on-start", "--max-cable-accel", f"{args.max_cable_accel:g}",
                                "--csv", csv_path, "--telemetry-rate",
                                f"{args.rate:g}", "--duration", "60"], stdout=ctl_out, stderr=subprocess.STDOUT)
        # Mid-move: the targets have been changing for 1.5 s (the CSV is flushed at least once a second).
        # The move is a slow one (7 cm/s at most): a TCG VM on a loaded host stalls the drives' process
        # for tens of ms, and at 1 m/s the drives' extrapolation over such a stall was a following error.
        moving = wait_for(lambda: moving_rows(csv_path, cables) > 1.5 * args.rate or ctl.poll() is not None, 60)
        alive = ctl.poll() is None
        check(moving and alive, f"the winches are moving under winch-controller ({moving_rows(csv_path, cables)} rows "
              "of changing targets)")
        # The kill must find the master operational mid-move, not already stopped by a fault of its own.
        before = open(ctl_out.name).read()
        operational = "fault:" not in before and "move aborted" not in before
        check(operational, "winch-controller operational when killed" + ("" if "fault:" not in before else ": " +
              " | ".join(l for l in before.splitlines() if "fault:" in l)))
        ctl.send_signal(signal.SIGKILL)
        if not operational:
            ctl.wait()
            drives.kill()
            drives.wait()
            candump.terminate()
            candump.wait()
            print("  cdpr-drives:", " | ".join(open(drives_out.name).read().strip().splitlines()[-4:]))
            return NOT_OPERATIONAL
        killed_at = time.time()
        ctl.wait()
        time.sleep(2.0)  # the drives notice, react and come to rest
        drives.send_signal(signal.SIGTERM)
        try:
            drives.wait(timeout=10)
        except subprocess.TimeoutExpired:
            drives.kill()
            drives.wait()
        time.sleep(0.2)
        candump.terminate()
        candump.wait()
    ctl_out.seek(0)
    print("  winch-controller (killed):", " | ".join(ctl_out.read().strip().splitlines()[-3:]))
    drives_out.seek(0)
    drive_text = drives_out.read()
    print("\n".join("  " + l for l in drive_text.strip().splitlines()))

    frames = read_capture(capture_path)
    check(len(frames) > 100, f"{len(frames)} frames captured")
    last_master = max((t for t, ident, _ in frames if from_master(ident, nodes)), default=None)
    check(last_master is not None and abs(last_master - killed_at) < 0.5,
          f"the master's last frame {0 if last_master is None else (last_master - killed_at) * 1e3:+.1f} ms from the kill")
    # The reaction objects were written at bring-up: SDO download requests (0x600 + node) per drive.
    for n in nodes:
        written = {int.from_bytes(d[1:3], "little") for t, ident, d in frames if ident == 0x600 + n and len(d) == 8
                   and d[0] & 0xE0 == 0x20}
        check({0x605A, 0x605E, 0x6085} <= written, f"node {n}: 0x605A, 0x605E and 0x6085 written at bring-up")
    reactions = {int(m.group(1)): m for m in re.finditer(
        r"node (\d+): (fault reaction|quick stop option) (-?\d+) at [0-9.]+ s from (-?[0-9.]+) counts/s, at rest "
        r"([0-9.]+) ms later over (-?[0-9.]+) counts \(ramp ([0-9.]+) counts/s\^2\)", drive_text)}
    # The kill must find the winches moving: the fastest drive at least 200 counts/s. In this move
    # some cables barely change length (59-184 counts/s seen at the kill under a loaded host), so a
    # drive's own ramp is checked against v/a and v^2/2a only when it was that fast itself: a ramp of
    # a few ms from a crawl is a tick or two of a stalled VM, not a measure of the reaction.
    speeds = [abs(float(m.group(4))) for m in reactions.values()]
    check(bool(speeds) and max(speeds) > 200.0,
          f"the winches were moving at the kill (fastest drive {max(speeds, default=0.0):.0f} counts/s)")
    for n in nodes:
        emcy = [t for t, ident, d in frames if ident == 0x80 + n and last_master is not None and t > last_master and any(d)]
        delay = (emcy[0] - last_master) * 1e3 if emcy else None
        check(delay is not None and delay <= CONSUMER_MS + 20.0,
              f"node {n}: its EMCY {'never came' if delay is None else f'{delay:.1f} ms'} after the master's last "
              f"frame (consumer time {CONSUMER_MS:.0f} ms)")
        m = reactions.get(n)
        check(m is not None, f"node {n}: a reaction reported by the drive")
        if m is None:
            continue
        kind, option, v, ms, dist, a = m.group(2), int(m.group(3)), abs(float(m.group(4))), float(m.group(5)), \
            abs(float(m.group(6))), float(m.group(7))
        check(kind == "fault reaction" and option == 2, f"node {n}: {kind} {option} (the configured 0x605E = 2: slow "
              "down on the quick-stop ramp)")
        if v <= 200.0:
            print(f"  --   node {n}: {v:.0f} counts/s at the kill, too slow for its ramp to be timed")
        elif a > 0:
            t_expect, d_expect = v / a * 1e3, v * v / (2 * a)
            # The drive runs every --tick-us (a few ticks late under a loaded VM): 15 % and 2 ms, on a
            # ramp of at least 50 ms. A stalled VM tick of 10 ms was seen on a 9 ms ramp; the distance,
            # which such a stall hardly moves, is checked on every ramp.
            if t_expect >= 50.0:
                check(abs(ms - t_expect) <= 0.15 * t_expect + 2.0,
                      f"node {n}: at rest {ms:.1f} ms later (v/a = {t_expect:.1f} ms)")
            else:
                print(f"  --   node {n}: at rest {ms:.1f} ms later (v/a = {t_expect:.1f} ms: too short to time)")
            check(abs(dist - d_expect) <= 0.15 * d_expect + 5.0,
                  f"node {n}: over {dist:.0f} counts (v^2/2a = {d_expect:.0f} counts)")
    if failures:
        print(f"kill master: FAIL ({len(failures)} checks, {WHERE})")
        return 1
    print(f"kill master: PASS ({len(nodes)} drives stopped on their own within the consumer time, {WHERE})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
