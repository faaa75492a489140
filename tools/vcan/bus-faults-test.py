#!/usr/bin/env python3
"""Faults on the bus (issue 40): winch-controller on vcan0, cdpr-drives on vcan1, cdpr-bus-faults
forwarding between the two; each row of docs/control-and-bus.md's fault table is one scenario: the
move begins, one fault is injected mid-move (by the injector on the bus, or by a drive itself), and
what the master and the drives did is read from two witnesses: candump's capture of both sides
(kernel timestamps) and the programs' own lines.

For a fault that must stop the robot: the fault named with its node (winch-controller's line), the
quick stop (controlword 0x0002) to every drive on the drives' side within the row's stated time of
the injection, every drive at rest (its TPDO position constant) within the stated time, and no
enabling controlword (0x000F) nor NMT start afterwards: nothing is enabled again without the
operator's RESET. For a fault the master tolerates: no fault line, no quick stop, the move goes on.

Usage: bus-faults-test.py --drives BIN --controller BIN --injector BIN --robot FILE --work DIR
         --from POSE --to POSE [--rows a,b,...] [--results DIR]
Writes RESULTS/<row>.txt (its checks, "PASS" or "FAIL" last); exit 0 when every row ran (each row's
verdict is its own CTest test: tools/vcan/bus-fault-row.sh), 1 when the rig itself failed.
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
NODES = [1, 2, 3, 4]
ATTEMPTS = 3


def row(name, how, inject, expect, cause=None, node=None, detect_periods=0.0, detect_ms=0.0, note=""):
    return dict(name=name, how=how, inject=inject, expect=expect, cause=cause, node=node,
                detect_periods=detect_periods, detect_ms=detect_ms, note=note)


# The table (docs/control-and-bus.md). `how`: "bus" (a command to cdpr-bus-faults) or "drive" (a
# command to cdpr-drives --faults-on-stdin). Detection time stated as periods of the cycle plus ms.
ROWS = [
    row("sync_drop_one", "bus", "drop sync {p1}", "tolerated", note="one SYNC lost: no TPDO that period (1 of 3 allowed)"),
    row("sync_loss", "bus", "drop sync 1.0", "stop", "missed TPDOs", 1, detect_periods=4),
    row("tpdo_drop", "bus", "drop tpdo:2 1.0", "stop", "missed TPDOs", 2, detect_periods=4),
    row("targets_drop", "bus", "drop targets:3 3.0", "stop", "following error", 3, detect_ms=3000),
    row("tpdo_delay_past_period", "bus", "delay tpdo 1.0 {p1_5}", "tolerated",
        note="each TPDO a period and a half late: one arrives every cycle, a period stale"),
    row("sync_delay_past_3_periods", "bus", "delay sync 1.0 {p4}", "stop", "missed TPDOs", 1, detect_periods=5),
    row("duplicate_sync_rpdo", "bus", "duplicate all 1.0", "tolerated", note="every frame twice, both ways"),
    row("reorder", "bus", "reorder all 1.0", "tolerated", note="each frame swapped with the next"),
    row("sync_jitter", "bus", "jitter 2.0 {p0_8}", "tolerated", note="each SYNC late by up to 0.8 period"),
    row("error_passive", "bus", "error passive", "tolerated", note="an error frame (error passive) is counted"),
    row("bus_off", "bus", "error bus-off", "stop", "bus-off", None, detect_periods=1),
    row("emcy", "drive", "emcy 2 0x2310", "stop", "emergency message", 2, detect_periods=1),
    row("reboot", "drive", "reboot 3", "stop", "unexpected boot-up", 3, detect_periods=1),
    row("heartbeat_stop", "drive", "heartbeat 1 off", "stop", "heartbeat timeout", 1, detect_periods=1, detect_ms=200),
]


class Rig:
    def __init__(self, args, name):
        self.args, self.name = args, name
        self.dir = os.path.join(args.work, name)
        os.makedirs(self.dir, exist_ok=True)
        for f in os.listdir(self.dir):
            os.remove(os.path.join(self.dir, f))
        self.capture = os.path.join(self.dir, "capture.log")
        self.csv = os.path.join(self.dir, "controller.csv")
        self.out = {k: open(os.path.join(self.dir, k + ".out"), "w+") for k in ("injector", "drives", "controller")}

    def text(self, k):
        self.out[k].flush()
        return open(self.out[k].name).read()

    def start(self):
        a = self.args
        self.candump = subprocess.Popen(["candump", "-L", "vcan0", "vcan1"], stdout=open(self.capture, "w"))
        self.injector = subprocess.Popen([a.injector, "--master", "vcan0", "--drives", "vcan1", "--seed", "40"],
                                         stdin=subprocess.PIPE, stdout=self.out["injector"], stderr=subprocess.STDOUT,
                                         text=True)
        self.drives = subprocess.Popen([a.drives, "--robot", a.robot, "--can", "vcan1", "--from", *a.from_pose,
                                        "--tick-us", "2000", "--faults-on-stdin"], stdin=subprocess.PIPE,
                                       stdout=self.out["drives"], stderr=subprocess.STDOUT, text=True)
        time.sleep(0.3)
        ok = wait_for(lambda: "forwarding" in self.text("injector") and "simulated CiA 402" in self.text("drives"), 20)
        self.controller = subprocess.Popen(
            [a.controller, "--robot", a.robot, "--can", "vcan0", "--rate", f"{a.rate:g}", "--from", *a.from_pose,
             "--to", *a.to_pose, "--T", f"{a.T:g}", "--no-lcm", "--no-realtime", "--enable-on-start",
             "--max-cable-accel", f"{a.max_cable_accel:g}", "--csv", self.csv, "--telemetry-rate", f"{a.rate:g}",
             "--duration", f"{a.duration:g}"], stdout=self.out["controller"], stderr=subprocess.STDOUT)
        return ok

    def moving(self):
        return moving_rows(self.csv) > 1.0 * self.args.rate

    def send(self, who, line):
        p = self.injector if who == "bus" else self.drives
        p.stdin.write(line + "\n")
        p.stdin.flush()

    def stop(self):
        for p in (self.controller, self.drives, self.injector):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in (self.controller, self.drives, self.injector):
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        time.sleep(0.2)
        self.candump.terminate()
        self.candump.wait()


def wait_for(predicate, timeout, step=0.05):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(step)
    return predicate()


def moving_rows(csv_path):
    if not os.path.exists(csv_path):
        return 0
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = [c for c in (rows[0].keys() if rows else []) if c.startswith("target_counts_")]
    rows = [r for r in rows if all(r.get(c, "nan") not in ("", "nan") for c in cols)]
    if not rows:
        return 0
    first = [float(rows[0][c]) for c in cols]
    return sum(1 for r in rows if any(abs(float(r[c]) - v) > 50 for c, v in zip(cols, first)))


def read_capture(path):
    frames = []
    for line in open(path):
        parts = line.split()
        if len(parts) != 3 or "#" not in parts[2]:
            continue
        ident, data = parts[2].split("#", 1)
        frames.append((float(parts[0].strip("()")), parts[1], int(ident, 16), bytes.fromhex(data)))
    return frames


def at_rest_time(frames, node, after):
    """When node's TPDO1 position (bytes 2..5) stopped changing for good after `after` (None: it
    never did; its last TPDO's time when it stopped sending, as a rebooted drive does)."""
    pos = [(t, int.from_bytes(d[2:6], "little", signed=True)) for t, iface, i, d in frames
           if iface == "vcan1" and i == 0x180 + node and len(d) >= 6 and t >= after]
    if not pos:
        return after
    last_change = after
    for (t0, p0), (t1, p1) in zip(pos, pos[1:]):
        if p1 != p0:
            last_change = t1
    return last_change


def run_row(args, spec, period):
    lines = []

    def check(ok, what):
        lines.append(f"  {'ok  ' if ok else 'FAIL'} {what}")
        return ok

    name = spec["name"]
    command = spec["inject"].format(p1=f"{0.9 * period:g}", p1_5=f"{1.5 * period * 1e6:.0f}",
                                    p4=f"{4.2 * period * 1e6:.0f}", p0_8=f"{0.8 * period * 1e6:.0f}")
    lines.append(f"row {name}: {command} ({spec['how']}), expect {spec['expect']}, {WHERE}")
    rig = Rig(args, name)
    ok = check(rig.start(), "injector and cdpr-drives up")
    moving = ok and wait_for(lambda: rig.moving() or rig.controller.poll() is not None, 60, step=0.25)
    before = rig.text("controller")
    ok = check(moving and rig.controller.poll() is None and "fault:" not in before,
               "the winches move under winch-controller, no fault before the injection") and ok
    injected = time.time()
    if ok:
        rig.send(spec["how"], command)
    time.sleep(args.observe)
    rig.stop()
    ctl, drv, inj = rig.text("controller"), rig.text("drives"), rig.text("injector")
    frames = read_capture(rig.capture)
    after = [f for f in frames if f[0] >= injected]
    quick = {n: min((t for t, iface, i, d in after if iface == "vcan1" and i == 0x300 + n and d[:2] == b"\x02\x00"),
                    default=None) for n in NODES}
    enable = [(t, i) for t, iface, i, d in after if iface == "vcan0" and 0x301 <= i <= 0x37F and len(d) == 2
              and d[0] & 0x0F == 0x0F and quick.get(i - 0x300) is not None and t > quick[i - 0x300]]
    starts = [t for t, iface, i, d in after if i == 0 and d[:1] == b"\x01" and iface == "vcan0"]
    faults = [l for l in ctl.splitlines() if "fault:" in l]
    if spec["expect"] == "tolerated":
        ok = check(not faults, "no fault" + ("" if not faults else ": " + faults[0])) and ok
        ok = check(all(v is None for v in quick.values()), "no quick stop on the bus") and ok
        ok = check(moving_rows(rig.csv) > 3.0 * args.rate or "move done" in ctl or "arrived" in ctl,
                   f"the move went on ({moving_rows(rig.csv)} rows of changing targets)") and ok
    else:
        want = spec["cause"]
        node_text = f"node {spec['node']}" if spec["node"] else ""
        named = [l for l in faults if want in l and node_text in l]
        ok = check(bool(named), f"fault '{want}'{' of ' + node_text if node_text else ''} reported" +
                   (": " + named[0].strip() if named else (": got " + faults[0].strip() if faults else ": none"))) and ok
        limit = (spec["detect_periods"] + 1) * period + spec["detect_ms"] * 1e-3 + args.slack
        for n in NODES:
            q = quick[n]
            if spec["name"] == "reboot" and n == spec["node"]:
                continue  # rebooted: pre-operational, disabled, deaf to PDOs
            ok = check(q is not None and q - injected <= limit,
                       f"node {n}: quick stop on the drives' side " +
                       ("never" if q is None else f"{(q - injected) * 1e3:.0f} ms after the injection") +
                       f" (stated {limit * 1e3:.0f} ms)") and ok
            if q is not None:
                rest = at_rest_time(frames, n, q)
                ramp = args.stop_ms * 1e-3
                ok = check(rest - q <= ramp, f"node {n}: at rest {(rest - q) * 1e3:.0f} ms after its quick stop "
                           f"(stated {args.stop_ms:.0f} ms)") and ok
        ok = check(not enable, "no enabling controlword after the stop" +
                   ("" if not enable else f": {len(enable)}, first to 0x{enable[0][1]:03X}")) and ok
        ok = check(not starts, "no NMT start after the fault") and ok
        if spec["name"] == "reboot":
            m = re.search(rf"node {spec['node']}: ([a-z ]+), position", drv)
            ok = check(m is not None and m.group(1) == "switch on disabled",
                       f"the rebooted node {spec['node']} ends {m.group(1) if m else '?'} (never re-enabled)") and ok
    lines.append("  injector: " + " | ".join(l for l in inj.splitlines() if "forwarded" in l))
    lines.append("  controller: " + " | ".join(l.strip() for l in faults[:2]))
    lines.append("  drives: " + " | ".join(l.strip() for l in drv.splitlines() if "at rest" in l or "position" in l))
    lines.append(f"  {len(frames)} frames captured")
    lines.append("PASS" if ok else "FAIL")
    return lines


def main():
    p = argparse.ArgumentParser()
    for k in ("drives", "controller", "injector", "robot", "work"):
        p.add_argument("--" + k, required=True)
    p.add_argument("--from", dest="from_pose", nargs=6, required=True)
    p.add_argument("--to", dest="to_pose", nargs=6, required=True)
    p.add_argument("--rows", default="")
    p.add_argument("--results", default="")
    p.add_argument("--rate", type=float, default=10.0)  # a TCG VM on a loaded host, a hop more than kill-master-test.py
    p.add_argument("--max-cable-accel", type=float, default=0.5)
    p.add_argument("--T", type=float, default=8.0)
    p.add_argument("--duration", type=float, default=30.0)
    p.add_argument("--observe", type=float, default=2.5)
    p.add_argument("--slack", type=float, default=0.1)     # s: a loaded VM's scheduling
    p.add_argument("--stop-ms", type=float, default=400.0)  # v/a on the 0.5 m/s^2 ramp from the move's speed, + slack
    args = p.parse_args()
    results = args.results or os.path.join(args.work, "results")
    os.makedirs(results, exist_ok=True)
    for iface in ("vcan1",):
        if subprocess.run(["ip", "link", "show", iface], capture_output=True).returncode != 0:
            subprocess.run(["ip", "link", "add", "dev", iface, "type", "vcan"], check=True)
            subprocess.run(["ip", "link", "set", "up", iface], check=True)
    wanted = [r for r in ROWS if not args.rows or r["name"] in args.rows.split(",")]
    period = 1.0 / args.rate
    for spec in wanted:
        start = time.monotonic()
        # A TCG VM on a loaded host can stall the processes long enough for the master to fault by
        # itself before the injection (missed TPDOs, a following error): that attempt tests nothing
        # and is run again, up to ATTEMPTS times (as tools/vcan/kill-master-test.py does).
        for attempt in range(1, ATTEMPTS + 1):
            lines = run_row(args, spec, period)
            if not any("FAIL the winches move" in l for l in lines):
                break
            print(f"row {spec['name']}: attempt {attempt} of {ATTEMPTS}: the master faulted by itself before the "
                  "injection", flush=True)
        lines.insert(1, f"  ({time.monotonic() - start:.1f} s)")
        print("\n".join(lines), flush=True)
        with open(os.path.join(results, spec["name"] + ".txt"), "w") as f:
            f.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
