#!/usr/bin/env python3
"""One way to fail above lib/ (CTest "rules_error_convention", label unit).

host/, tools/ and targets/ fail by returning an `Error` or a `Result<T>` (host/include/cdpr/host/error.hpp)
whose Status names the cause and whose message says it; programs exit with the one table of
host/include/cdpr/host/exit_code.hpp. Three older ways are refused:

  out-param   a non-const `std::string&` (or `std::string*`) parameter named error, why, reason,
              problem or message: the failure's text handed back beside a bool or a Status;
  string-status  a string literal that spells a status ("kPlotFailed", "kInvalidArgument"): a status is
              a `Status`, its name comes from status_name();
  empty-ok    a `check_*`/`validate_*` function returning std::string, where "" means success.

error_convention_allowlist.txt names what breaks a rule today (`RULE FILE`): may only shrink.

Usage: error_convention_check.py SOURCE_DIR [--allowlist F]
       error_convention_check.py --self-test DIR   the rules against DIR/fixtures/error_convention/{good,bad}
Exit 0 pass, 1 fail, 2 usage.
"""
import os
import re
import sys

EXTS = (".cpp", ".hpp", ".h", ".cc")
OUT_PARAM = re.compile(r"(?<!const )std::string\s*[&*]\s*(error|why|reason|problem|message)\b")
STRING_STATUS = re.compile(r'"(k[A-Z][A-Za-z]+)"')
EMPTY_OK = re.compile(r"\bstd::string\s+(check_\w*|validate_\w*)\s*\(")


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", lambda m: re.sub(r"[^\n]", " ", m.group(0)), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def check(top, allow):
    problems, used = [], set()
    for d in ("host", "tools", "targets"):
        for root, dirs, files in os.walk(os.path.join(top, d)):
            dirs[:] = sorted(x for x in dirs if x not in ("fixtures", "__pycache__"))
            for f in sorted(files):
                if not f.endswith(EXTS):
                    continue
                rel = os.path.relpath(os.path.join(root, f), top).replace(os.sep, "/")
                with open(os.path.join(root, f), encoding="utf-8", errors="replace") as fh:
                    text = strip_comments(fh.read())
                for rule, pattern, what in (
                    ("out-param", OUT_PARAM, "a std::string& error out-parameter: return an Error or a Result"),
                    ("string-status", STRING_STATUS, "a status spelt as a string: pass a Status"),
                    ("empty-ok", EMPTY_OK, 'a check returning std::string ("" = ok): return an Error'),
                ):
                    for m in pattern.finditer(text):
                        if (rule, rel) in allow:
                            used.add((rule, rel))
                            continue
                        line = 1 + text.count("\n", 0, m.start())
                        problems.append(f"{rel}:{line}: {rule}: {what} ({m.group(0).strip()})")
    stale = sorted(allow - used)
    return problems, stale


def read_allowlist(path):
    allow = set()
    if path and os.path.isfile(path):
        for line in open(path, encoding="utf-8"):
            line = line.split("#", 1)[0].strip()
            if line:
                rule, rel = line.split()
                allow.add((rule, rel))
    return allow


def self_test(rules_dir):
    base = os.path.join(rules_dir, "fixtures", "error_convention")
    good, _ = check(os.path.join(base, "good"), set())
    bad, _ = check(os.path.join(base, "bad"), set())
    kinds = {p.split(": ")[1] for p in bad}
    ok = not good and kinds == {"out-param", "string-status", "empty-ok"}
    print("error convention self-test:", "pass" if ok else "FAIL", "(good:", good, "bad:", bad, ")")
    return 0 if ok else 1


def main(argv):
    if len(argv) == 3 and argv[1] == "--self-test":
        return self_test(argv[2])
    if len(argv) not in (2, 4) or (len(argv) == 4 and argv[2] != "--allowlist"):
        print(__doc__)
        return 2
    allowlist = argv[3] if len(argv) == 4 else os.path.join(os.path.dirname(__file__), "error_convention_allowlist.txt")
    allow = read_allowlist(allowlist)
    problems, stale = check(argv[1], allow)
    for p in problems:
        print(p)
    for rule, rel in stale:
        print(f"note: allowlist entry '{rule} {rel}' no longer needed: delete the line")
    print(f"error convention: {len(problems)} problem(s); allowlist {len(allow)} entries")
    return 1 if problems or stale else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
