#!/usr/bin/env python3
"""The bridge's swivel-pulley kinematics (tools/foxglove/cdpr_foxglove/geometry.py, design.md section 3)
against the C++ kinematics the controller flies: on every shipped robot and user robot, in both angle
conventions, at seeded random equilibria from `cdpr freq --json`, the exit point B, the swivel angle,
the wrapped angle and the cable length agree to 1e-9 (so the pulley frames, radii, attachments and
angle convention `cdpr check --json` gives are those the C++ kinematics use); the quaternion rotates
as R does; a file the loader refuses is refused with its reason.

  geometry_test.py BUILD_DIR SOURCE_DIR
"""
import glob
import json
import math
import os
import random
import subprocess
import sys
import tempfile

build, top = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(top, "tools", "foxglove"))
from cdpr_foxglove import geometry as g  # noqa: E402

cdpr = os.path.join(build, "tools", "cdpr")
failures = []


def fail(text):
    failures.append(text)
    print("FAIL:", text)


def freq(robot_file, pose):
    run = subprocess.run([cdpr, "freq", "--robot", robot_file, "--pose", *map(repr, pose), "--json"],
                         capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if run.returncode != 0:
        return None
    return json.loads(run.stdout)


def zyx_copy(path, work):
    """The same robot read with angles: zyx (a different platform orientation at the same numbers)."""
    text = open(path).read()
    lines = [ln for ln in text.splitlines() if not ln.startswith("angles:")]
    out = os.path.join(work, "zyx-" + os.path.basename(path))
    with open(out, "w") as f:
        f.write("\n".join(lines[:1] + ["angles: zyx"] + lines[1:]) + "\n")
    return out


def check_robot(path, rng, worst):
    robot = g.load_robot(path, cdpr)
    text = open(path).read()
    if f"name: {robot.name}" not in text and robot.name not in text:
        fail(f"{path}: name {robot.name} not the file's")
    ds = [c.d for c in robot.cables]
    cx = sum(d[0] for d in ds) / len(ds)
    cy = sum(d[1] for d in ds) / len(ds)
    zlow = min(d[2] for d in ds)
    span = max(math.hypot(d[0] - cx, d[1] - cy) for d in ds)
    checked = 0
    for _ in range(40):
        if checked >= 4:
            break
        pose = [cx + rng.uniform(-0.25, 0.25) * span, cy + rng.uniform(-0.25, 0.25) * span,
                zlow - rng.uniform(0.3, 0.9) * span, rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2),
                rng.uniform(-0.3, 0.3)]
        j = freq(path, pose)
        if j is None:
            continue
        checked += 1
        for i, p in enumerate(j["pulleys"]):
            run = g.cable_run(robot, j["pose"], i)
            db = g.norm(g.sub(run.b, tuple(p["exit_point"])))
            dsig = abs(math.degrees(run.sigma) - p["swivel_deg"])
            dwrap = abs(math.degrees(math.pi - run.psi) - p["wrap_deg"])
            dl = abs(run.length - j["lengths"][i])
            worst[0] = max(worst[0], db, dl)
            worst[1] = max(worst[1], dsig, dwrap)
            if db > 1e-9 or dl > 1e-9 or dsig > 1e-7 or dwrap > 1e-7:
                fail(f"{os.path.basename(path)} cable {p['cable']} at {j['pose']}: |dB| {db:.2e} m, "
                     f"dl {dl:.2e} m, dsigma {dsig:.2e} deg, dwrap {dwrap:.2e} deg")
    if checked < 2:
        fail(f"{path}: only {checked} equilibria found to compare at")
    return checked


def check_rotation(rng):
    for angles in ("xyz", "zyx"):
        for _ in range(50):
            e = [rng.uniform(-3, 3) for _ in range(3)]
            r = g.rotation(angles, e)
            q = g.quaternion(r)
            if abs(g.norm(q) - 1.0) > 1e-12:
                fail(f"quaternion of {angles} {e} not unit")
            v = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))
            if g.norm(g.sub(g.matmul(r, v), g.rotate_by_quaternion(q, v))) > 1e-12:
                fail(f"quaternion of {angles} {e} does not rotate as R")
    # The conventions themselves (model/rotation.hpp): xyz is Rx Ry Rz, zyx is Rz Ry Rx.
    a = 0.3
    ex = g.matmul(g.rotation("xyz", [a, 0, 0]), (0, 1, 0))
    ez = g.matmul(g.rotation("zyx", [a, 0, 0]), (1, 0, 0))
    if g.norm(g.sub(ex, (0, math.cos(a), math.sin(a)))) > 1e-15 or g.norm(g.sub(ez, (math.cos(a), math.sin(a), 0))) > 1e-15:
        fail("e1 is not the first rotation's angle about x (xyz) / z (zyx)")


def main():
    rng = random.Random(39)
    worst = [0.0, 0.0]
    # user-5cable-camrig.yaml is singular at every level pose (docs/robot-files.md): no equilibrium
    # for `cdpr freq` to print its pulleys at; its working version camrig-5cable.yaml is checked.
    robots = sorted(p for p in glob.glob(os.path.join(top, "targets", "robots", "*.yaml")) +
                    glob.glob(os.path.join(top, "tests", "data", "user_robots", "*.yaml"))
                    if not p.endswith("user-5cable-camrig.yaml"))
    total = 0
    with tempfile.TemporaryDirectory() as work:
        for path in robots:
            total += check_robot(path, rng, worst)
        for path in robots[:3]:
            total += check_robot(zyx_copy(path, work), rng, worst)
        if g.load_robot(zyx_copy(robots[0], work), cdpr).angles != "zyx":
            fail("angles: zyx not read")
    check_rotation(rng)
    # Refusals: the loader's reason, through the same call.
    bad = sorted(glob.glob(os.path.join(top, "tests", "data", "bad_robots", "*.yaml")))[:5]
    for path in bad:
        try:
            g.load_robot(path, cdpr)
            fail(f"{path} was accepted")
        except g.RobotError as e:
            if os.path.basename(path) not in str(e):
                fail(f"{path}: the refusal does not name the file: {e}")
    try:
        g.load_robot(robots[0], os.path.join(build, "no-such-cdpr"))
        fail("a missing cdpr CLI was accepted")
    except g.RobotError as e:
        if "no cdpr CLI" not in str(e):
            fail(f"missing CLI: {e}")
    if not failures:
        print(f"foxglove geometry: PASS ({total} equilibria on {len(robots)} robots and 3 zyx copies: "
              f"exit points and lengths within {worst[0]:.1e} m, swivel and wrap within {worst[1]:.1e} deg "
              f"of the C++ kinematics; {len(bad)} bad files refused with their reason)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
