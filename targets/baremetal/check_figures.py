#!/usr/bin/env python3
"""The chip's figures from the emulated run's report (paper_move.cpp's "# cost", "# stack" lines), held
against the limits below: each is the figure measured when it was set (docs/firmware-rules.md, "On the
chip") plus a margin of about 25 %, so that a regression above the margin fails; a figure that falls
leaves its limit standing (lower it by hand, with the new measurement). Also fails when a figure is
missing or zero (the board did not measure). Budget: a 400 MHz Cortex-M7 at 1 kHz has 400 000 cycles a
period; these limits keep WinchController::process under a fifth of it even at one cycle per instruction.
--self-test: the figures as measured pass, each one above its limit fails, a missing one fails.
Usage: check_figures.py TARGET_REPORT | --self-test"""
import re
import sys

# name: (limit, measured when set)
LIMITS = {
    "moving max": (67000, 53690),     # instructions of the costliest process() while moving
    "moving mean": (12000, 9421),
    "holding max": (16000, 12615),
    "holding mean": (2300, 1767),
    "stack planning": (45000, 35788),  # bytes: planning, the dry run, IK, equilibrium and modes at ζs
    "stack cycle": (16384, 12256),     # bytes: the cycle (bring-up to arrival), the stack painted afresh
    "static ram": (65536, 51136),      # bytes: .data + .bss (the 128 KiB stack region apart)
}


def figures(path):
    text = open(path, encoding="ascii", errors="replace").read()
    got = {}
    for state in ("moving", "holding"):
        m = re.search(rf"^# cost {state}: periods (\d+), instructions per period max (\d+) \(period -?\d+\) mean (\d+)$",
                      text, re.M)
        if m:
            got[f"{state} max"], got[f"{state} mean"] = int(m.group(2)), int(m.group(3))
    m = re.search(r"^# stack: planning (\d+) B, cycle (\d+) B of \d+ B; static RAM (\d+) B$", text, re.M)
    if m:
        got["stack planning"], got["stack cycle"], got["static ram"] = map(int, m.groups())
    return got


def held(got, say=print):
    ok = True
    for name, (limit, measured) in LIMITS.items():
        value = got.get(name, 0)
        verdict = "ok" if 0 < value <= limit else "FAIL"
        ok &= verdict == "ok"
        say(f"  {name:15s} {value:8d}  (limit {limit}, measured {measured} when set): {verdict}")
    return ok


def self_test():
    measured = {name: m for name, (_, m) in LIMITS.items()}
    quiet = lambda _: None
    if not held(measured, quiet):
        print("FAIL: self-test: the measured figures fail their own limits")
        return 1
    for name, (limit, _) in LIMITS.items():
        if held(dict(measured, **{name: limit + 1}), quiet) or held({k: v for k, v in measured.items() if k != name}, quiet):
            print(f"FAIL: self-test: {name} above its limit, or missing, passed")
            return 1
    print("figures self-test: each figure above its limit, or missing, fails")
    return 0


def main():
    if sys.argv[1] == "--self-test":
        return self_test()
    ok = held(figures(sys.argv[1]))
    print(f"chip figures: {'within their limits' if ok else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
