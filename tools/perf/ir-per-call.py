#!/usr/bin/env python3
"""Instructions per call of one function from a callgrind output file.

Usage: ir-per-call.py CALLGRIND_OUT FUNCTION_PREFIX
Sums the calls to every function whose name starts with FUNCTION_PREFIX (callgrind's `calls=` lines,
callers outside the function only) and the inclusive cost of those calls, and prints
"<calls> calls, <Ir> Ir, <Ir/call> Ir per call". With --toggle-collect on the same function the
total Ir equals the inclusive cost; this reads the call count that valgrind's summary does not print.
"""
import re
import sys


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    path, prefix = sys.argv[1], sys.argv[2]
    names = {}
    current_fn = None
    target_ids = set()
    calls = 0
    inclusive = 0
    pending_cfn = None
    pending_calls = None
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            line = line.rstrip("\n")
            m = re.match(r"^(c?fn)=\((\d+)\)(?: (.*))?$", line)
            if m:
                kind, fid, name = m.group(1), m.group(2), m.group(3)
                if name is not None:
                    names[fid] = name
                    if name.startswith(prefix):
                        target_ids.add(fid)
                if kind == "fn":
                    current_fn = fid
                else:
                    pending_cfn = fid
                continue
            m = re.match(r"^calls=(\d+)", line)
            if m:
                pending_calls = int(m.group(1))
                continue
            if pending_calls is not None:
                # The cost line of the call just announced: "<position> <Ir>".
                parts = line.split()
                if pending_cfn in target_ids and current_fn not in target_ids:
                    calls += pending_calls
                    inclusive += int(parts[-1]) if len(parts) >= 2 else 0
                pending_calls = None
                pending_cfn = None
    if calls == 0:
        print(f"no calls to {prefix!r} found in {path}", file=sys.stderr)
        return 1
    print(f"{calls} calls, {inclusive} Ir, {inclusive / calls:.0f} Ir per call")
    return 0


if __name__ == "__main__":
    sys.exit(main())
