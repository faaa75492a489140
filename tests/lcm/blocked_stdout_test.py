#!/usr/bin/env python3
"""The control thread alone is real time and never blocks on I/O (issue 20).

winch-controller (simulated drives, LCM with a key, in the private network namespace the caller made)
runs a move; then
  1. each of its threads' scheduling policy, read with sched_getscheduler on every tid of
     /proc/PID/task: the control thread (the main one) SCHED_FIFO, every other (LCM, planner,
     publisher) SCHED_OTHER -- when this machine grants SCHED_FIFO at all;
  2. mid-move its stdout becomes a full pipe nobody reads (this test fills it and stops reading), and
     it gets SIGTERM: the move must still stop along its path and the drives be disabled, with no
     stall of the cycle (no stall near the 4 s the pipe stays full, no heartbeat loss, no fault). Then the pipe is
     read again and the program ends.
Before issue 20 the cycle printed its lines itself: blocked in printf it missed its heartbeats.
Usage: blocked_stdout_test.py BUILD_DIR SOURCE_DIR   (inside unshare -n, loopback multicast up)
"""
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time

build, top = sys.argv[1], sys.argv[2]
wc = os.path.join(build, "targets/winch-controller/winch-controller")
robot = os.path.join(top, "targets/robots/unibo-4cable.yaml")
work = tempfile.mkdtemp()
key = os.path.join(work, "operator.key")
subprocess.run([os.path.join(build, "tools/cdpr"), "keygen", "--out", key], check=True, stdout=subprocess.DEVNULL)
failures = []


def fail(why):
    print("FAIL: " + why)
    failures.append(why)


r, w = os.pipe()
err = open(os.path.join(work, "stderr"), "w+")
proc = subprocess.Popen([wc, "--robot", robot, "--from", "0.36", "-0.82", "-0.37", "-0.35", "0.51", "0.12",
                         "--to", "1.82", "0.55", "-0.37", "0.38", "-0.25", "0", "--duration", "20", "--enable-on-start",
                         "--command-key", key, "--lcm-url", "udpm://239.255.76.67:7667?ttl=0"],
                        stdout=w, stderr=err)
out = b""
reading = threading.Event()
reading.set()


def reader():
    global out
    while True:
        reading.wait()
        chunk = os.read(r, 65536)
        if not chunk:
            return
        out += chunk


t = threading.Thread(target=reader, daemon=True)
t.start()
deadline = time.time() + 20
while b"move started" not in out and time.time() < deadline and proc.poll() is None:
    time.sleep(0.02)
if b"move started" not in out:
    fail("no move started: " + out.decode(errors="replace"))
    proc.kill()
    sys.exit(1)

# 1. Each thread's policy.
names = {}
fifo, other = [], []
for tid in sorted(int(x) for x in os.listdir("/proc/%d/task" % proc.pid)):
    try:
        names[tid] = open("/proc/%d/task/%d/comm" % (proc.pid, tid)).read().strip()
        policy = os.sched_getscheduler(tid)
    except OSError:
        continue
    (fifo if policy == os.SCHED_FIFO else other).append(tid)
desc = ", ".join("%s %s" % (names[t], "SCHED_FIFO" if t in fifo else "SCHED_OTHER") for t in sorted(names))
print("threads: " + desc)
if b"SCHED_FIFO priority 80" in out:
    if fifo != [proc.pid]:
        fail("SCHED_FIFO threads %s, not the control thread (%d) alone" % (fifo, proc.pid))
    if len(other) < 3:
        fail("expected the publisher, command and planner threads at SCHED_OTHER: " + desc)
    for n in ("cdpr-publisher", "cdpr-commands", "cdpr-planner"):
        if n not in names.values():
            fail("no thread named " + n + ": " + desc)
else:
    print("NOT CHECKED here: SCHED_FIFO is not granted on this machine (every thread is SCHED_OTHER)")

# 2. stdout full, nobody reading; SIGTERM mid-move.
reading.clear()
time.sleep(0.05)
# The pipe is filled through an open file description of its own: O_NONBLOCK set on `w` would be
# set on the one winch-controller's stdout shares (a fork shares descriptions), and its writes would
# then fail with EAGAIN instead of blocking, losing its lines (the test failed so, now and then).
filler = os.open("/proc/self/fd/%d" % w, os.O_WRONLY | os.O_NONBLOCK)
filled = 0
try:
    while True:
        filled += os.write(filler, b"#" * 4096)
except BlockingIOError:
    pass
os.close(filler)
print("stdout: a full pipe (%d bytes written by the test), not read for 4 s; SIGTERM mid-move" % filled)
time.sleep(0.4)
proc.send_signal(signal.SIGTERM)
time.sleep(3.6)
os.close(w)
reading.set()
try:
    rc = proc.wait(timeout=20)
except subprocess.TimeoutExpired:
    proc.kill()
    rc = proc.wait()
    fail("winch-controller did not end once its stdout was read again")
t.join(timeout=5)
text = out.decode(errors="replace").replace("#", "")
err.seek(0)
text_err = err.read()
summary = [l for l in text.splitlines() if l.startswith("stopped ")]
print("exit %d; %s" % (rc, summary[0] if summary else "no summary"))
for l in text.splitlines():
    if "cycle latency" in l or "step time" in l:
        print(l)
if rc != 0:
    fail("exit %d: %s" % (rc, text_err.strip()))
if "signal: stopping the move along its path first" not in text:
    fail("no shaped stop on SIGTERM:\n" + text)
for bad in ("heartbeat", "fault", "following error,"):
    if bad in text:
        fail("'%s' in the output:\n%s" % (bad, text))
m = re.search(r"(\d+) periods dropped after stalls", text)
if not m:
    fail("no summary:\n" + text)
elif int(m.group(1)) > 250:
    # A cycle blocked on the pipe loses the 4 s it stays full (2000 periods at 500 Hz); a loaded host
    # stalls the whole process for about 100 ms now and then (this machine's CPU quota: 50 periods,
    # seen with a plain 2 ms sleep loop too). Half a second tells them apart.
    fail("%s periods dropped: the cycle stalled as if blocked on its stdout" % m.group(1))
if "stopped cleanly" not in text:
    fail("not a clean stop:\n" + text)
print("blocked stdout: " + ("FAIL" if failures else "PASS"))
sys.exit(1 if failures else 0)
