#!/usr/bin/env python3
"""python-canopen 2.4.1 as the other side of vcan0 (issue 22), run natively or in the VM.

(a) python-canopen as the master (BaseNode402, its SDO client, NMT, PDO configuration from our EDS)
    brings cdpr-drives' simulated drives to Operation Enabled in CSP, streams targets with SYNC and
    reads the actual positions back;
(b) winch-controller as the master brings up python-canopen LocalNodes built from the same EDS (a
    small CiA 402 state machine around them here) and streams a shaped move; the targets they
    received equal the setpoints the master logged (its CSV);
(d) that run, recorded by candump, decoded by python-canopen's own classes: the SDO downloads by an
    SdoServer of a LocalNode built from the DCF (what it ends up holding equals the DCF's values), the
    PDOs by the DCF's PDO maps, NMT and heartbeats by its state tables.
Usage: peer_test.py --drives BIN --controller BIN --robot FILE --dcf-dir DIR --work DIR --from POSE --to POSE
"""
import argparse
import csv
import os
import subprocess
import sys
import threading
import time

import can
import canopen
from canopen.nmt import NMT_STATES

WHERE = os.environ.get("CDPR_INTEROP_WHERE", "natively")
failures = []


def check(ok, what):
    print(f"interop: {'ok' if ok else 'FAIL'}: {what}")
    if not ok:
        failures.append(what)


def wait_until(predicate, timeout, step=0.005):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(step)
    return predicate()


class FrameCounter(can.Listener):
    def __init__(self):
        self.counts = {}

    def on_message_received(self, msg):
        self.counts[msg.arbitration_id] = self.counts.get(msg.arbitration_id, 0) + 1


def part_a(args, eds, node_ids):
    print(f"interop (a): python-canopen {canopen.__version__} as the master of cdpr-drives, {WHERE}")
    drives = subprocess.Popen([args.drives, "--robot", args.robot, "--can", "vcan0", "--from", *args.from_pose],
                              stdout=subprocess.PIPE, text=True)
    print(drives.stdout.readline().strip())
    net = canopen.Network()
    net.connect(interface="socketcan", channel="vcan0")
    counter = FrameCounter()
    net.notifier.add_listener(counter)
    try:
        nodes = []
        booted = set()
        for i in node_ids:
            node = canopen.BaseNode402(i, eds)
            node.TIMEOUT_SWITCH_STATE_FINAL = node.TIMEOUT_SWITCH_STATE_SINGLE = 5.0  # a TCG VM is slow
            node.TIMEOUT_CHECK_TPDO = node.TIMEOUT_SWITCH_OP_MODE = 2.0
            net.add_node(node)
            node.nmt.add_heartbeat_callback(lambda state, i=i: booted.add(i) if state == 0 else None)
            nodes.append(node)
        t0 = time.monotonic()
        net.nmt.send_command(0x82)  # reset communication, every node
        check(wait_until(lambda: booted == set(node_ids), 10), f"boot-up of nodes {node_ids} after NMT reset")
        start = {}
        for node in nodes:
            node.sdo[0x1017].raw = 100                    # heartbeat producer, ms
            node.sdo["Interpolation time period"][1].raw = 20  # x 10^-3 s: the SYNC period below
            node.sdo["Interpolation time period"][2].raw = -3
            node.tpdo.read(from_od=True)                  # the EDS's PDO layout ...
            node.rpdo.read(from_od=True)
            node.tpdo[1].trans_type = 1                   # ... statusword + position on every SYNC
            node.tpdo[1].enabled = True
            node.tpdo[2].enabled = False
            node.rpdo[1].trans_type = 1                   # target position, taken at SYNC
            node.rpdo[2].trans_type = 255                 # controlword, at once
            node.tpdo.save()
            node.rpdo.save()
            node.setup_402_state_machine(read_pdos=False)
            node.op_mode = "CYCLIC SYNCHRONOUS POSITION"
            check(node.op_mode == "CYCLIC SYNCHRONOUS POSITION", f"node {node.id}: 0x6061 shows CSP")
            start[node.id] = node.sdo["Position actual value"].raw
            node.rpdo[1]["Target position"].raw = start[node.id]
        net.nmt.state = "OPERATIONAL"
        # SYNC from the kernel (python-can's periodic send is SocketCAN's broadcast manager): a
        # python thread stalled by the VM cannot make it late, which a CSP drive would extrapolate
        # through and, after 10 periods, fault on as a SYNC loss (a real master's SYNC is timed too).
        net.sync.start(0.02)
        for node in nodes:
            node.rpdo[1].transmit()
            node.state = "OPERATION ENABLED"
            check(node.state == "OPERATION ENABLED", f"node {node.id}: Operation Enabled")
        bring_up = time.monotonic() - t0
        print(f"interop (a): bring-up by python-canopen: {bring_up:.3f} s ({len(nodes)} drives, {WHERE})")
        # Stream a ramp, one target per node and SYNC: each SYNC heard (python-canopen's subscribe)
        # sends the next targets, latched by the following SYNC; the positions come back in the
        # TPDOs (callbacks, no blocking read). After a stall the latest target is sent, so the ramp
        # may take a longer step but never goes back.
        steps, step = 60, 150
        read = {n.id: [] for n in nodes}
        heard, sent = [0], [0]

        def on_sync(can_id, data, timestamp):
            heard[0] += 1
            for node in nodes:
                node.rpdo[1]["Target position"].raw = start[node.id] + step * min(heard[0], steps)
                node.rpdo[1].transmit()
                sent[0] += 1

        for node in nodes:
            node.tpdo[1].add_callback(lambda m, i=node.id: read[i].append(m["Position actual value"].raw))
        before = dict(counter.counts)
        net.subscribe(0x80, on_sync)
        cycles = steps + 10
        check(wait_until(lambda: heard[0] >= cycles, 30), f"{cycles} SYNCs heard while streaming ({heard[0]})")
        net.unsubscribe(0x80, on_sync)
        # A stalled python sent the last targets late (its SYNC callbacks ran in a burst): SYNC runs on
        # until every drive reports its goal, or 10 s.
        wait_until(lambda: all(read[n.id] and abs(read[n.id][-1] - start[n.id] - step * steps) <= 1 for n in nodes), 10)
        syncs = counter.counts.get(0x80, 0) - before.get(0x80, 0)
        rpdos = sent[0]  # a socket does not hear its own frames
        received = sum(counter.counts.get(0x180 + n.id, 0) - before.get(0x180 + n.id, 0) for n in nodes)
        print(f"interop (a): frames per cycle: {(syncs + rpdos + received) / max(syncs, 1):.2f} ({rpdos} RPDOs, {syncs} "
              f"SYNCs, {received} TPDOs over the stream)")
        for node in nodes:
            r = read[node.id]
            goal = start[node.id] + step * steps
            # The TPDO samples the position at the SYNC, as the drive finishes the segment: 1 count
            # short is the encoder not yet over the line. A SYNC the drive handles late (the VM
            # stalled it) is extrapolated, then re-interpolated: a reading can fall back a little.
            back = max([a - b for a, b in zip(r, r[1:])] + [0])
            check(bool(r) and abs(r[-1] - goal) <= 1,
                  f"node {node.id}: position read back {r[-1] if r else None} = the last target {goal} (within a count)")
            check(bool(r) and all(start[node.id] - 2 * step <= v <= goal + 2 * step for v in r) and r[0] >= start[node.id] - 1,
                  f"node {node.id}: positions follow the ramp ({r[0] if r else None} .. {r[-1] if r else None}, none beyond it by "
                  f"2 steps; largest fall back {back} counts)")
            check(len(set(r)) > steps // 2, f"node {node.id}: {len(set(r))} distinct positions over {steps} targets")
        for node in nodes:  # the statusword still comes with SYNC
            node.state = "SWITCH ON DISABLED"
            check(node.state == "SWITCH ON DISABLED", f"node {node.id}: disabled again")
        net.sync.stop()
        return start
    finally:
        net.disconnect()
        drives.terminate()
        out, _ = drives.communicate(timeout=10)
        print(out.strip())


class Drive402:
    """A CiA 402 power state machine and an ideal CSP axis around a python-canopen LocalNode."""
    STATUS = {"SWITCH ON DISABLED": 0x0040, "READY TO SWITCH ON": 0x0021, "SWITCHED ON": 0x0023,
              "OPERATION ENABLED": 0x0027, "QUICK STOP ACTIVE": 0x0007, "FAULT": 0x0008}

    def __init__(self, net, node_id, eds, position):
        self.node = canopen.LocalNode(node_id, eds)
        net.add_node(self.node)
        self.state, self.position, self.pending = "SWITCH ON DISABLED", position, position
        self.received, self.pdo_ready, self.lock = [], False, threading.Lock()
        self.node.add_read_callback(self.on_read)
        net.subscribe(0x000, self.on_nmt)
        net.subscribe(0x080, self.on_sync)

    def on_read(self, index, subindex, od):
        return {0x6041: self.STATUS[self.state], 0x6064: self.position}.get(index)

    def on_nmt(self, can_id, data, timestamp):
        cmd, target = data[0], data[1]
        if target not in (0, self.node.id):
            return
        if cmd in (0x81, 0x82):
            # CiA 301: after a reset the node sends its boot-up and enters pre-operational by itself;
            # python-canopen's NmtSlave only changes state on a received command, so we do it here.
            self.node.nmt.send_command(0x82)   # INITIALISING: sends the boot-up message
            self.node.nmt.send_command(0x80)   # PRE-OPERATIONAL: heartbeat per 0x1017
            self.pdo_ready = False
        elif cmd == 0x01:
            # The master configured the PDOs over SDO into this node's dictionary: take them.
            self.node.rpdo.read()
            self.node.tpdo.read()
            for m in self.node.rpdo.values():
                if m.enabled:
                    m.add_callback(self.on_rpdo)
            self.pdo_ready = True

    def on_rpdo(self, pdo_map):
        with self.lock:
            for var in pdo_map:
                if var.index == 0x607A:
                    self.pending = var.raw
                    self.received.append(var.raw)
                elif var.index == 0x6040:
                    self.controlword(var.raw)

    def controlword(self, cw):
        s = self.state
        if cw & 0x80:
            s = "SWITCH ON DISABLED" if s == "FAULT" else s
        elif cw & 0x02 == 0:
            s = "SWITCH ON DISABLED"
        elif cw & 0x04 == 0:
            s = "QUICK STOP ACTIVE" if s == "OPERATION ENABLED" else "SWITCH ON DISABLED"
        elif cw & 0x0F == 0x06:
            s = "READY TO SWITCH ON"
        elif cw & 0x0F == 0x07 and s in ("READY TO SWITCH ON", "SWITCHED ON", "OPERATION ENABLED"):
            s = "SWITCHED ON"
        elif cw & 0x0F == 0x0F and s in ("SWITCHED ON", "OPERATION ENABLED", "QUICK STOP ACTIVE"):
            s = "OPERATION ENABLED"
        self.state = s

    def on_sync(self, can_id, data, timestamp):
        if not self.pdo_ready or self.node.nmt.state != "OPERATIONAL":
            return
        with self.lock:
            if self.state == "OPERATION ENABLED":
                self.position = self.pending   # an ideal CSP axis reaches each target within the period
            for m in self.node.tpdo.values():
                if not m.enabled or not 1 <= m.trans_type <= 240:
                    continue
                for var in m:
                    var.raw = {0x6041: self.STATUS[self.state], 0x6064: self.position}.get(var.index, 0)
                m.transmit()


def part_b(args, eds, node_ids, start, cables):
    print(f"interop (b): winch-controller as the master of python-canopen LocalNodes, {WHERE}")
    capture_path = os.path.join(args.work, "capture.log")
    capture_file = open(capture_path, "w")
    candump = subprocess.Popen(["candump", "-L", "vcan0"], stdout=capture_file)
    net = canopen.Network()
    net.connect(interface="socketcan", channel="vcan0")
    drives = {i: Drive402(net, i, eds, start[i]) for i in node_ids}
    time.sleep(0.5)
    csv_path = os.path.join(args.work, "controller.csv")
    rate = args.rate
    cmd = [args.controller, "--robot", args.robot, "--can", "vcan0", "--rate", str(rate), "--from", *args.from_pose,
           "--to", *args.to_pose, "--no-lcm", "--no-realtime", "--enable-on-start", "--csv", csv_path, "--telemetry-rate", str(rate),
           "--duration", str(args.duration)]
    t0 = time.monotonic()
    ctl = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    elapsed = time.monotonic() - t0
    net.disconnect()
    time.sleep(0.3)
    candump.terminate()
    candump.wait()
    capture_file.close()
    print(ctl.stdout.strip())
    print(ctl.stderr.strip())
    check(ctl.returncode == 0, f"winch-controller exited {ctl.returncode} after {elapsed:.1f} s")
    rows = list(csv.DictReader(open(csv_path))) if os.path.exists(csv_path) else []
    for i, name in zip(node_ids, cables):
        logged = collapse(int(r[f"target_counts_{name}"]) for r in rows)
        got = collapse(drives[i].received)
        if got and logged and logged[0] != got[0] and got[0] in logged:
            logged = logged[logged.index(got[0]):]  # the CSV starts before the first target is sent
        check(len(got) > 20 and got == logged[:len(got)] and len(logged) - len(got) <= 1,
              f"node {i} (cable {name}): the {len(got)} targets it received = the setpoints the master logged "
              f"({len(logged)})")
    return capture_path, {i: d.received for i, d in drives.items()}


def collapse(values):
    out = []
    for v in values:
        if not out or out[-1] != v:
            out.append(v)
    return out


def part_d(args, capture_path, node_ids, dcf_files, received_first):
    print(f"interop (d): the candump capture decoded by python-canopen's classes, {WHERE}")
    frames = []
    for line in open(capture_path):
        parts = line.split()
        if len(parts) != 3 or "#" not in parts[2]:
            continue
        ident, data = parts[2].split("#", 1)
        frames.append((float(parts[0].strip("()")), int(ident, 16), bytes.fromhex(data)))
    check(len(frames) > 100, f"{len(frames)} frames in the capture")
    # Two python-canopen networks fed from the capture with Network.notify(): one holds a LocalNode
    # per drive built from its DCF (its SdoServer answers on an in-process virtual bus), the other a
    # RemoteNode per drive whose PDO maps are the DCF's configuration.
    bus = can.Bus(interface="virtual", channel="cdpr-replay", receive_own_messages=False)
    sdo_net, pdo_net = canopen.Network(bus), canopen.Network()
    replicas, decoded, enabled = {}, {i: [] for i in node_ids}, {}
    for i in node_ids:
        replicas[i] = canopen.LocalNode(i, dcf_files[i])
        sdo_net.add_node(replicas[i])
        remote = canopen.RemoteNode(i, dcf_files[i])
        pdo_net.add_node(remote)
        remote.pdo.read(from_od=True)
        remote.rpdo[1].add_callback(lambda m, i=i: decoded[i].append(m["Target position"].raw))
        remote.tpdo[1].add_callback(lambda m, i=i: enabled.setdefault(i, m.timestamp)
                                    if m["Statusword"].raw & 0x6F == 0x27 else None)
    states, syncs, nmt = {}, [], []
    for t, ident, data in frames:
        if ident == 0:
            nmt.append(data[0])
        elif ident == 0x80:
            syncs.append(t)
        elif 0x700 < ident < 0x780 and len(data) == 1:
            states.setdefault(ident - 0x700, []).append(NMT_STATES.get(data[0], "?"))
        (sdo_net if 0x600 < ident < 0x680 else pdo_net).notify(ident, data, t)
    reset_at = next((t for t, ident, data in frames if ident == 0 and data[0] == 0x82), 0.0)
    start_at = next((t for t, ident, data in frames if ident == 0 and data[0] == 0x01), 0.0)
    check(len(enabled) == len(node_ids), f"every node reports Operation Enabled in its TPDO ({sorted(enabled)})")
    if enabled:
        print(f"interop (d): bring-up by winch-controller: NMT reset to NMT start {start_at - reset_at:.3f} s, to every "
              f"drive Operation Enabled {max(enabled.values()) - reset_at:.3f} s ({len(node_ids)} drives, {WHERE})")
    check(nmt[:1] == [0x82] and 0x01 in nmt, f"NMT: reset communication first, then start ({[hex(c) for c in nmt]})")
    for i in node_ids:
        seen = collapse(states.get(i, []))
        check("INITIALISING" in seen and "OPERATIONAL" in seen, f"node {i} heartbeats: {' -> '.join(seen[:4])}")
        od = canopen.import_od(dcf_files[i])
        mismatched = []
        configured = 0
        for obj in od.values():
            for var in ([obj] if isinstance(obj, canopen.objectdictionary.ODVariable) else obj.values()):
                if var.value is None:
                    continue
                configured += 1
                got = replicas[i].data_store.get(var.index, {}).get(var.subindex)
                if got is None or var.decode_raw(got) != var.value:
                    mismatched.append(f"0x{var.index:04X}:{var.subindex} {got} != {var.value}")
        check(configured > 15 and not mismatched,
              f"node {i}: the {configured} values its SdoServer decoded from the capture = the DCF's" +
              (f" (differ: {mismatched})" if mismatched else ""))
        check(collapse(decoded[i])[:len(received_first[i])] == collapse(received_first[i])[:len(decoded[i])] and
              len(decoded[i]) > 20, f"node {i}: {len(decoded[i])} RPDO targets decoded by the DCF's PDO map = "
                                    f"what the LocalNode received")
    gaps = [b - a for a, b in zip(syncs, syncs[1:])]
    between = []
    count = None
    for t, ident, data in frames:
        if ident == 0x80:
            if count is not None:
                between.append(count)
            count = 0
        elif count is not None:
            count += 1
    tail = between[len(between) // 4:]
    if tail:
        print(f"interop (d): {len(syncs)} SYNCs, period {sum(gaps) / len(gaps) * 1e3:.1f} ms; frames per cycle "
              f"(SYNC included): mean {1 + sum(tail) / len(tail):.2f}, max {1 + max(tail)}")
    bus.shutdown()


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--drives", required=True)
    p.add_argument("--controller", required=True)
    p.add_argument("--robot", required=True)
    p.add_argument("--dcf-dir", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--rate", type=int, default=50)
    p.add_argument("--duration", type=float, default=12.0)
    p.add_argument("--nodes", type=int, nargs="+", required=True)
    p.add_argument("--cables", nargs="+", required=True)
    p.add_argument("--from", dest="from_pose", nargs=6, required=True)
    p.add_argument("--to", dest="to_pose", nargs=6, required=True)
    args = p.parse_args()
    eds = os.path.join(args.dcf_dir, "cdpr-virtual-drive.eds")
    dcf = {i: os.path.join(args.dcf_dir, f"{os.path.basename(args.robot)[:-5]}-{c}.dcf")
           for i, c in zip(args.nodes, args.cables)}
    print(f"interop: python-canopen {canopen.__version__}, python-can {can.__version__}, {WHERE}")
    start = part_a(args, eds, args.nodes)
    # (b) starts the LocalNodes where the simulated drives were at --from (their positions read in (a)).
    capture, received = part_b(args, eds, args.nodes, start, args.cables)
    part_d(args, capture, args.nodes, dcf, received)
    print(f"interop: {'PASS' if not failures else 'FAIL'} ({len(failures)} failed checks, {WHERE})")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
