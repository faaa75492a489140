#!/usr/bin/env python3
"""Compares the reports of paper_move.cpp's two runs (qemu_move_test.sh): the host's and the emulated
chip's. Every frame ("M" master, "D" drives) and event line must be identical, in the same order;
commanded lengths ("L", m) within 1e-9 m; quantities ("Q") within 1e-9 relative. Lines starting
with '#' are for people and not compared. Prints what it compared and the largest differences;
exit status 1 on the first mismatch (which it prints with its line number).
--self-test: the comparison must fail on the target report with one frame's byte changed, and with
one commanded length moved by 2e-9 m.
Usage: compare_runs.py [--self-test] HOST_REPORT TARGET_REPORT"""
import contextlib
import io
import struct
import sys

LENGTH_TOL = 1e-9  # m
QUANTITY_TOL = 1e-9  # relative


def value(bits):
    return struct.unpack(">d", bytes.fromhex(bits))[0]


def lines(path):
    with open(path, encoding="ascii", errors="replace") as f:
        return [(n, line.split()) for n, line in enumerate(f, 1) if line.strip() and not line.startswith("#")]


def compare(host, target):
    if len(host) != len(target):
        print(f"FAIL: {len(host)} report lines on the host, {len(target)} on the target")
    counts = {}
    worst = {"L": 0.0, "Q": 0.0}
    differing = {"L": 0, "Q": 0}
    for (hn, h), (tn, t) in zip(host, target):
        kind = h[0]
        counts[kind] = counts.get(kind, 0) + 1
        if kind in ("L", "Q") and len(h) == len(t) and t[0] == kind and h[1] == t[1]:
            for a, b in zip(h[2:], t[2:]):
                x, y = value(a), value(b)
                d = abs(x - y) if kind == "L" else abs(x - y) / max(1.0, abs(x))
                differing[kind] += a != b
                worst[kind] = max(worst[kind], d)
                if d > (LENGTH_TOL if kind == "L" else QUANTITY_TOL):
                    print(f"FAIL: host line {hn} / target line {tn}: {' '.join(h)} vs {' '.join(t)} ({d:.3g})")
                    return False, counts, worst, differing
        elif h != t:
            print(f"FAIL: host line {hn} / target line {tn} differ:\n  host:   {' '.join(h)}\n  target: {' '.join(t)}")
            return False, counts, worst, differing
    return len(host) == len(target), counts, worst, differing


def self_test(host, target):
    def changed(kind, edit):
        out = [(n, list(t)) for n, t in target]
        k = next(i for i, (_, t) in enumerate(out) if t[0] == kind and edit(t))
        return out, out[k][0]
    def flip_byte(t):
        if t[3] == "0":
            return False
        t[4] = t[4][:-1] + ("0" if t[4][-1] != "0" else "1")
        return True
    def move_length(t):
        x = value(t[2])
        if x == 0.0:
            return False
        t[2] = struct.pack(">d", x + 2e-9).hex()
        return True
    for what, edit, kind in (("a frame's byte", flip_byte, "M"), ("a length by 2e-9 m", move_length, "L")):
        bad, line = changed(kind, edit)
        with contextlib.redirect_stdout(io.StringIO()):  # the mismatch it prints is expected
            caught = not compare(host, bad)[0]
        if not caught:
            print(f"FAIL: self-test: {what} changed (target line {line}) was not caught")
            return 1
    print("compare self-test: a changed frame byte and a length moved by 2e-9 m are caught")
    return 0


def main():
    if sys.argv[1] == "--self-test":
        return self_test(lines(sys.argv[2]), lines(sys.argv[3]))
    ok, counts, worst, differing = compare(lines(sys.argv[1]), lines(sys.argv[2]))
    print(f"compared: {counts.get('M', 0)} master frames, {counts.get('D', 0)} drive frames, "
          f"{counts.get('E', 0)} events: {'identical' if ok else 'NOT identical'}; "
          f"{counts.get('L', 0)} periods of commanded lengths: max difference {worst['L']:.3g} m "
          f"({differing['L']} values not bit-identical); {counts.get('Q', 0)} quantities: "
          f"max relative difference {worst['Q']:.3g} ({differing['Q']} not bit-identical)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
