#!/usr/bin/env python3
"""One verb for one period (CTest "rules_period_verb", label unit).

Every periodic object of lib/ and host/ (an object called once per control period with the time passed
in, CANopenNode's `CO_*_process(..., timeDifference_us)`) advances by a method named `process`, and
no header of lib/include or host/include declares a member or free function named `step`, `cycle`,
`update`, `advance` or `tick` (those words meant five things; "step" is left to integrators' sub-steps,
which are private and named for what they do, e.g. `integrate_step`).

PERIODIC below lists the periodic types and the header that declares each: the check fails when one
of them no longer declares `process(` (renamed, or moved without updating the list) and when a header
declares one of the retired verbs.

Usage: period_verb_check.py SOURCE_DIR
       period_verb_check.py --self-test DIR   the rule against DIR/fixtures/period_verb/{good,bad}
Exit 0 pass, 1 fail, 2 usage.
"""
import os
import re
import sys

PERIODIC = {
    "WinchController": "lib/include/cdpr/control/winch_controller.hpp",
    "SetpointGenerator": "lib/include/cdpr/motion/setpoint_generator.hpp",
    "ElasticTensionFilter": "lib/include/cdpr/dynamics/cable_elasticity.hpp",
    "DriveMaster": "lib/include/cdpr/bus/drive_master.hpp",
    "SdoConfigurator": "lib/include/cdpr/bus/sdo_configurator.hpp",
    "HeartbeatProducer": "lib/include/cdpr/bus/heartbeat.hpp",
    "HeartbeatConsumer": "lib/include/cdpr/bus/heartbeat.hpp",
    "ControlLoop": "host/include/cdpr/host/control/control_loop.hpp",
    "BusLoop": "host/include/cdpr/host/app/bus_loop.hpp",
    "Simulation": "host/include/cdpr/host/sim/simulation.hpp",
    "VirtualDrive": "host/include/cdpr/host/sim/virtual_drive.hpp",
    "DriveSimulator": "host/include/cdpr/host/sim/drive_simulator.hpp",
}
RETIRED = ("step", "cycle", "update", "advance", "tick")
# A function declaration: a return type (or `virtual`/`static`/...) then the name and '('.
DECL = re.compile(r"(?:^|[\s;{}])(?:[\w:<>,*&]+\s+)+(?P<name>" + "|".join(RETIRED) + r")\s*\(", re.M)
TYPE = re.compile(r"\b(?:class|struct)\s+(?P<name>\w+)\b[^;{]*\{", re.M)


def strip(text):
    text = re.sub(r"/\*.*?\*/", lambda m: re.sub(r"[^\n]", " ", m.group(0)), text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    return re.sub(r'"(?:\\.|[^"\\\n])*"', '""', text)


def body_of(text, start):
    """The text of the braces that open at or after `start`."""
    i = text.index("{", start)
    depth = 0
    for j in range(i, len(text)):
        depth += {"{": 1, "}": -1}.get(text[j], 0)
        if depth == 0:
            return text[i : j + 1]
    return text[i:]


def check(top, periodic):
    problems = []
    for root in ("lib/include", "host/include"):
        for d, dirs, files in os.walk(os.path.join(top, root)):
            dirs.sort()
            for f in sorted(files):
                if not f.endswith((".hpp", ".h")):
                    continue
                path = os.path.join(d, f)
                rel = os.path.relpath(path, top)
                with open(path, encoding="utf-8", errors="replace") as fh:
                    text = strip(fh.read())
                for m in DECL.finditer(text):
                    line = 1 + text.count("\n", 0, m.start("name"))
                    problems.append(f"{rel}:{line}: declares `{m.group('name')}(`: the period verb is `process`")
    for name, header in sorted(periodic.items()):
        path = os.path.join(top, header)
        if not os.path.isfile(path):
            problems.append(f"{header}: missing (periodic type {name}: update PERIODIC in {__file__})")
            continue
        with open(path, encoding="utf-8", errors="replace") as fh:
            text = strip(fh.read())
        found = [m for m in TYPE.finditer(text) if m.group("name") == name]
        if not found:
            problems.append(f"{header}: no class {name} (update PERIODIC)")
        elif not re.search(r"\bprocess\s*\(", body_of(text, found[0].start())):
            problems.append(f"{header}: {name} declares no process(...): every periodic type advances by process")
    return problems


def self_test(rules_dir):
    base = os.path.join(rules_dir, "fixtures", "period_verb")
    fixture = {"Ticker": "lib/include/cdpr/bus/ticker.hpp"}
    good, bad = check(os.path.join(base, "good"), fixture), check(os.path.join(base, "bad"), fixture)
    ok = not good and len(bad) >= 2
    print("period verb self-test:", "pass" if ok else "FAIL", "(good:", good, "bad:", bad, ")")
    return 0 if ok else 1


def main(argv):
    if len(argv) == 3 and argv[1] == "--self-test":
        return self_test(argv[2])
    if len(argv) != 2:
        print(__doc__)
        return 2
    problems = check(argv[1], PERIODIC)
    for p in problems:
        print(p)
    print(f"period verb: {len(PERIODIC)} periodic types, each with process(); {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
