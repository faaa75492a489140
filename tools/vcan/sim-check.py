#!/usr/bin/env python3
"""Checks cdpr-sim's run over a real kernel vcan0 against the same run on the loopback bus.

  sim-check.py EXIT_CODE VCAN_JSON LOOPBACK_JSON WHERE

The move must complete with no slack cable, and the plant's residual (its residual_definition: peak
|free coordinate - goal value| after arrival) and minimum tensions must match the loopback run's:
the bus carries the same setpoints, a frame or two later at most.
"""
import json
import sys


def main():
    code, vcan_path, loop_path, where = sys.argv[1:5]
    tag = f"sim over vcan0 ({where})"
    if code != "0":
        print(f"{tag}: FAIL: cdpr-sim exited {code}")
        return 1
    try:
        vcan = json.load(open(vcan_path))
        loop = json.load(open(loop_path))
    except (OSError, ValueError) as e:
        print(f"{tag}: FAIL: no summary ({e})")
        return 1
    problems = []
    if vcan["status"] != "ok":
        problems.append(f"status {vcan['status']}")
    mv, ml = vcan["moves"][0], loop["moves"][0]
    if not mv["completed"]:
        problems.append("the move did not complete")
    for k, (a, b) in enumerate(zip(mv["residual_plant"], ml["residual_plant"])):
        if abs(a - b) > 0.05 * b + 2e-4:
            problems.append(f"residual {mv['free_coordinates'][k]} {a:.5f} rad vs {b:.5f} on loopback")
    for i, (a, b) in enumerate(zip(mv["min_tension_plant"], ml["min_tension_plant"])):
        if abs(a - b) > 0.05 * abs(b) + 0.5:
            problems.append(f"cable {i + 1} minimum tension {a:.2f} N vs {b:.2f} N on loopback")
    residual = " ".join(f"{x:.4f}" for x in mv["residual_plant"])
    tensions = " ".join(f"{x:.2f}" for x in mv["min_tension_plant"])
    if problems:
        print(f"{tag}: FAIL: " + "; ".join(problems))
        return 1
    print(f"{tag}: PASS: STD_T-IS completed, residual {residual} rad, minimum tensions {tensions} N "
          f"(loopback: {' '.join(f'{x:.4f}' for x in ml['residual_plant'])} rad); "
          f"{vcan['simulated_s']:.2f} s simulated in {vcan['wall_s']:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
