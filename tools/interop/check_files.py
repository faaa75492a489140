#!/usr/bin/env python3
"""python-canopen's own EDS/DCF parser reads every file the project writes, without a warning.

Usage: check_files.py FILE.eds|FILE.dcf ...
Each file goes through canopen.import_od() with every log record of WARNING and above and every
Python warning counted as a failure. Values that its parser would drop silently (a DefaultValue or
ParameterValue it cannot convert: it catches the ValueError) are failures too: every such key of the
file must come out as a value of the object dictionary. A DCF must carry its node id and bit rate.
"""
import configparser
import logging
import re
import sys
import warnings

import canopen


class Collect(logging.Handler):
    def __init__(self):
        super().__init__(logging.WARNING)
        self.records = []

    def emit(self, record):
        self.records.append(record.getMessage())


def check(path, node_id=None):
    problems = []
    handler = Collect()
    logging.getLogger().addHandler(handler)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            od = canopen.import_od(path, node_id)
        except Exception as e:  # a parser error is the failure we report, whatever its type
            return [f"import_od failed: {type(e).__name__}: {e}"]
    logging.getLogger().removeHandler(handler)
    problems += [f"warning: {m}" for m in handler.records]
    problems += [f"warning: {w.message}" for w in caught]
    ini = configparser.RawConfigParser(strict=True)
    ini.optionxform = str
    ini.read(path)
    for section in ini.sections():
        m = re.match(r"^([0-9A-Fa-f]{4})(?:sub([0-9A-Fa-f]+))?$", section)
        if not m:
            continue
        index, sub = int(m.group(1), 16), int(m.group(2) or "0", 16)
        try:
            var = od[index] if m.group(2) is None else od[index][sub]
        except KeyError:
            if ini.get(section, "ObjectType", fallback="0x7") in ("0x7", "7"):
                problems.append(f"[{section}] is not in python-canopen's dictionary")
            continue
        if not isinstance(var, canopen.objectdictionary.ODVariable):
            continue
        # Without a node id, python-canopen keeps a $NODEID default unresolved (the EDS is checked
        # again with one).
        unresolved = var.relative and od.node_id is None
        if ini.has_option(section, "DefaultValue") and var.default is None and not unresolved:
            problems.append(f"[{section}] DefaultValue={ini.get(section, 'DefaultValue')} was dropped")
        if ini.has_option(section, "ParameterValue") and var.value is None:
            problems.append(f"[{section}] ParameterValue={ini.get(section, 'ParameterValue')} was dropped")
    if path.endswith(".dcf"):
        if od.node_id is None or not 1 <= od.node_id <= 127:
            problems.append(f"no node id in [DeviceComissioning] (got {od.node_id})")
        if not od.bitrate:
            problems.append("no Baudrate in [DeviceComissioning]")
    return problems


def main(paths):
    if not paths:
        print("check_files: FAIL: no files given")
        return 1
    failed = 0
    for path in paths:
        problems = check(path)
        if path.endswith(".eds"):  # its $NODEID defaults, resolved for a node
            problems += [f"as node 5: {p}" for p in check(path, 5)]
        if problems:
            failed += 1
            print(f"check_files: FAIL: {path}")
            for p in problems:
                print(f"  {p}")
        else:
            print(f"check_files: ok: {path} (python-canopen {canopen.__version__})")
    print(f"check_files: {len(paths) - failed} of {len(paths)} files read cleanly by python-canopen {canopen.__version__}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
