#!/usr/bin/env python3
"""Every source has its test, found by its name (CTest "rules_test_map", label unit).

Every .cpp of lib/src/ and host/ has a test named for it (tests/**/<name>_test.cpp, .py or .sh), or a
line in test_map.txt naming the tests that check it and why: `SOURCE: TEST [TEST ...] -- why`.
A line is checked too:
  - the source exists and has no test of its own name (else: delete the line);
  - each test named exists, and reaches the source: it includes the source's header, or names one of
    the types or functions the header declares or the source defines, or an LCM type it uses (so a
    line cannot point at a test that does not touch the code). `TEST@program` says the test reaches
    the source only through a program it runs (winch-controller, cdpr-sim, cdpr-drives, cdpr,
    cdpr-command): the test must run one. Those lines are the sources with no direct test;
  - a reason is given.

Usage: test_map_check.py SOURCE_DIR [--map F]
       test_map_check.py --self-test DIR   the rule against DIR/fixtures/test_map
Exit 0 pass, 1 fail, 2 usage.
"""
import os
import re
import sys

from rule_main import rule_main

TEST_EXTS = ("_test.cpp", "_test.py", "_test.sh")
DECL = re.compile(r"^\s*(?:template\s*<[^>]*>\s*)?(?:[\w:<>,*&]+\s+)+(?:\w+::)*([A-Za-z_]\w+)\s*\(", re.M)
TYPE = re.compile(r"\b(?:class|struct|enum class|enum)\s+([A-Z]\w+)")
PROGRAM = re.compile(r"winch-controller|cdpr-sim|cdpr-drives|cdpr-command|run_program\(CDPR_\w+")
KEYWORDS = {"return", "if", "while", "for", "switch", "sizeof", "static_cast", "operator", "explicit"}


def sources(top):
    out = []
    for base in ("lib/src", "host"):
        for root, dirs, files in os.walk(os.path.join(top, base)):
            dirs[:] = sorted(d for d in dirs if d not in ("include", "fixtures"))
            out += [os.path.relpath(os.path.join(root, f), top).replace(os.sep, "/") for f in sorted(files)
                    if f.endswith(".cpp")]
    return sorted(out)


def tests(top):
    out = {}
    for root, dirs, files in os.walk(os.path.join(top, "tests")):
        dirs[:] = sorted(d for d in dirs if d not in ("fixtures", "rules", "data"))
        for f in files:
            if f.endswith((".cpp", ".py", ".sh", ".inc")):
                out[os.path.relpath(os.path.join(root, f), top).replace(os.sep, "/")] = None
    return out


def header_of(src):
    if src.startswith("lib/src/"):
        return "cdpr/" + src[len("lib/src/"):-4] + ".hpp", "lib/include/"
    return "cdpr/host/" + src[len("host/"):-4] + ".hpp", "host/include/"


def names_of(top, src):
    """The types and functions the source's header declares and the source defines (6+ letters)."""
    inc, root = header_of(src)
    texts = [open(os.path.join(top, src), encoding="utf-8", errors="replace").read()]
    if os.path.exists(os.path.join(top, root + inc)):
        texts.append(open(os.path.join(top, root + inc), encoding="utf-8", errors="replace").read())
    names = set()
    for t in texts:
        names |= set(DECL.findall(t)) | set(TYPE.findall(t)) | set(re.findall(r"\bcdpr::(\w+_t)\b", t))
    return {n for n in names if len(n) >= 6 and n not in KEYWORDS}


def read_map(path):
    entries, bad = {}, []
    for n, line in enumerate(open(path, encoding="utf-8"), 1):
        line = line.rstrip("\n")
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        m = re.match(r"^(\S+\.cpp):\s+(.+?)\s+--\s+(\S.*)$", line)
        if not m:
            bad.append(f"{path}:{n}: not `SOURCE: TEST [TEST ...] -- why`: {line}")
            continue
        entries[m.group(1)] = (n, m.group(2).split(), m.group(3))
    return entries, bad


def check(top, map_path, label="test map"):
    srcs = sources(top)
    all_tests = tests(top)
    by_name = {os.path.basename(t) for t in all_tests}
    entries, fails = read_map(map_path)
    texts = {}

    def text(t):
        if t not in texts:
            texts[t] = open(os.path.join(top, t), encoding="utf-8", errors="replace").read()
        return texts[t]

    own = 0
    for s in srcs:
        stem = os.path.basename(s)[:-4]
        has_own = any(stem + e in by_name for e in TEST_EXTS)
        own += has_own
        if has_own:
            if s in entries:
                fails.append(f"{map_path}:{entries[s][0]}: {s} has its own test now: delete the line")
            continue
        if s not in entries:
            fails.append(f"{s}: no tests/**/{stem}_test.cpp and no line in test_map.txt saying where it is tested")
            continue
        n, named, _ = entries[s]
        inc, _ = header_of(s)
        names = names_of(top, s)
        for t in named:
            through_program = t.endswith("@program")
            t = t[: -len("@program")] if through_program else t
            if t not in all_tests:
                fails.append(f"{map_path}:{n}: {s}: no test file {t}")
                continue
            body = text(t)
            if through_program:
                if not PROGRAM.search(body):
                    fails.append(f"{map_path}:{n}: {s}: {t}@program runs none of the programs")
                continue
            if inc in body or any(re.search(r"\b" + re.escape(x) + r"\b", body) for x in names):
                continue
            fails.append(f"{map_path}:{n}: {s}: {t} neither includes {inc} nor names anything it declares "
                         f"or defines ({', '.join(sorted(names)[:6]) or 'nothing of 6+ letters'})")
    for s, (n, _, _) in entries.items():
        if s not in srcs:
            fails.append(f"{map_path}:{n}: {s}: no such source: delete the line")
    only_programs = sorted(s for s, (_, named, _) in entries.items() if all(t.endswith("@program") for t in named))
    for f in fails:
        print(f)
    print(f"{label}: {'FAIL' if fails else 'PASS'} ({len(srcs)} sources: {own} with a test of their name, "
          f"{len(entries)} mapped in test_map.txt, {len(only_programs)} of them tested only through a program: "
          f"{' '.join(os.path.basename(x) for x in only_programs) or 'none'})")
    return 1 if fails else 0


def self_test(rules_dir):
    fx = os.path.join(rules_dir, "fixtures", "test_map")
    import contextlib
    import io
    ok = True
    for case, want in (("good", 0), ("bad", 1)):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            rc = check(os.path.join(fx, case), os.path.join(fx, case, "test_map.txt"), "fixture")
        out = buf.getvalue()
        if rc != want:
            ok = False
            print(f"test-map self-test: FAIL: fixture {case} gave {rc}, wanted {want}:\n{out}")
        if case == "bad":
            for what in ("no tests/**/unmapped_test.cpp", "has its own test now", "no test file",
                         "neither includes", "no such source", "not `SOURCE"):
                if what not in out:
                    ok = False
                    print(f"test-map self-test: FAIL: the bad fixture does not give '{what}':\n{out}")
    if ok:
        print("test-map self-test: PASS (the good fixture passes; the bad one fails in each of 6 ways)")
    return 0 if ok else 1


def main(argv):
    here = os.path.dirname(os.path.abspath(__file__))
    return rule_main(argv, __doc__, check, self_test, "--map", os.path.join(here, "test_map.txt"))


if __name__ == "__main__":
    sys.exit(main(sys.argv))
