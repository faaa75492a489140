#!/usr/bin/env python3
"""The function-length rule (CTest "rules_function_length", label unit): no function in lib/, host/,
targets/ or tools/ longer than 100 lines.

A function's length is the lines of its body, from the line of its opening brace to the line of its
closing brace. Bodies are found by brace matching over the source with comments, string and
character literals (raw strings too) and preprocessor lines blanked out; at namespace and class
scope a brace opens a function body when what precedes it is a declarator (a name, its parameter
list, then only qualifiers, a trailing return type or a constructor's initialiser list). Lambdas and
local classes count toward the function that holds them.

Today's offenders are in function_length_allowlist.txt (`path:function length`), the lengths they
had when listed. The check fails on a function over the limit that is not listed, and on a listed
one that grew; it says when a listed one is gone or shrank below the limit (remove its line). It
prints the list's size so that it can be seen to shrink.

Usage: function_length_check.py SOURCE_DIR [--allowlist F] [--list] [--limit N]
       function_length_check.py --file F...     print every function of these files and its length
       function_length_check.py --self-test DIR the parser against DIR/fixtures/functions.cpp
Exit 0 pass, 1 fail, 2 usage.
"""
import os
import re
import sys

LIMIT = 100
MAIN_LIMIT = 80  # a main() under targets/
DIRS = ("lib", "host", "targets", "tools")
EXTS = (".cpp", ".hpp", ".h", ".cc", ".hh", ".cxx", ".ipp", ".inl")
CONTROL = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignas", "static_assert",
           "noexcept", "throw", "requires", "defined", "__attribute__", "alignof", "typeid"}


def blank(text):
    """Comments, literals and preprocessor lines replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(text)
    at_line_start = True
    while i < n:
        c = text[i]
        if at_line_start and c in " \t":
            out.append(c)
            i += 1
            continue
        if at_line_start and c == "#":
            # a directive, with its continuation lines
            while i < n and text[i] != "\n":
                if text[i] == "\\" and i + 1 < n and text[i + 1] == "\n":
                    out.append(" \n")
                    i += 2
                    continue
                out.append(" ")
                i += 1
            continue
        at_line_start = False
        if c == "\n":
            at_line_start = True
            out.append(c)
            i += 1
            continue
        if text.startswith("//", i):
            while i < n and text[i] != "\n":
                out.append(" ")
                i += 1
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        m = re.compile(r'(?:u8|u|U|L)?R"([^()\\\s]{0,16})\(').match(text, i)
        if m and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            end = text.find(")" + m.group(1) + '"', m.end())
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('"' + re.sub(r"[^\n]", " ", text[i + 1 : j - 1]) + '"')
            i = j
            continue
        if c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum())):
            # (a ' between digits is a digit separator: 1'000)
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (j - i - 1) + c)
            i = j + 1
            continue
        out.append(c)
        i += 1
    return "".join(out)


def matching(s, i, open_ch, close_ch):
    """Index of the bracket closing the one at i."""
    depth = 0
    for j in range(i, len(s)):
        if s[j] == open_ch:
            depth += 1
        elif s[j] == close_ch:
            depth -= 1
            if depth == 0:
                return j
    return len(s) - 1


def paren_groups(h):
    """(start, end) of each top-level (...) group of a header."""
    groups = []
    depth = 0
    for j, c in enumerate(h):
        if c == "(":
            if depth == 0:
                start = j
            depth += 1
        elif c == ")":
            depth -= 1
            if depth == 0:
                groups.append((start, j))
    return groups


NAME_BEFORE = re.compile(r"((?:[A-Za-z_]\w*\s*(?:<[^;{}()]*>)?\s*::\s*)*"
                         r"(?:operator\s*\(\s*\)|operator\s*[^\s\w(]+|operator\s+[A-Za-z_][\w:<>\s\*&]*|~?[A-Za-z_]\w*))\s*$")
QUALIFIERS = re.compile(r"^(\s|const\b|volatile\b|noexcept\b|override\b|final\b|mutable\b|&|&&|"
                        r"->\s*[\w:<>,\s\*&\[\]]+|throw\s*\(\s*\))*$")


def init_list_colon(h):
    """Index of the `:` that starts a constructor's initialiser list in a header, or -1."""
    depth = 0
    for j, c in enumerate(h):
        if c in "(<[":
            depth += 1
        elif c in ")>]":
            depth -= 1
        elif c == ":" and depth == 0 and h[j - 1 : j] != ":" and h[j + 1 : j + 2] != ":":
            return j
    return -1


def function_name(h):
    """The declared function's name if the header h (text before a `{`) declares one, else None."""
    h = h.strip()
    colon = init_list_colon(h)
    if colon > 0 and re.search(r"\)\s*(noexcept\s*)?$", h[:colon]):
        name = declarator_name(h[:colon])
        if name is not None:
            return name
    return declarator_name(h)


def declarator_name(h):
    h = h.strip()
    if not h or h.endswith("=") or re.search(r"(^|[^=!<>])=($|[^=])", re.sub(r"\([^()]*\)", "", h)) and "operator" not in h:
        return None  # an initialiser
    if re.match(r"^(template\s*<.*>\s*)?(inline\s+)?namespace\b", h) or h.startswith("extern"):
        return None
    groups = paren_groups(h)
    # the parameter list: the last group not preceded by noexcept/decltype/... and followed by
    # qualifiers only, or by a constructor's initialiser list
    for start, end in reversed(groups):
        before = h[:start]
        m = NAME_BEFORE.search(before)
        if not m:
            continue
        name = re.sub(r"\s*(::|<|>|,)\s*", r"\1", " ".join(m.group(1).split()))
        base = name.split("::")[-1]
        if base in CONTROL:
            continue
        after = h[end + 1 :]
        if QUALIFIERS.match(after):
            return name
        return None
    return None


def strip_template(h):
    """A header without its leading `template <...>` clauses."""
    while True:
        m = re.match(r"^\s*template\s*<", h)
        if not m:
            return h
        depth, j = 1, m.end()
        while j < len(h) and depth:
            depth += {"<": 1, ">": -1}.get(h[j], 0)
            j += 1
        h = h[j:]


SCOPE = re.compile(r"\b(class|struct|union)\b")


def functions(text):
    """(name, first line, length in lines) of every function body in a C++ source."""
    s = blank(text)
    found = []

    def line_of(i):
        return 1 + s.count("\n", 0, i)

    def walk(lo, hi, scope):
        head = lo
        i = lo
        while i < hi:
            c = s[i]
            if c in ";}":
                head = i + 1
                i += 1
                continue
            if c == "(":
                i = matching(s, i, "(", ")") + 1
                continue
            if c != "{":
                i += 1
                continue
            close = matching(s, i, "{", "}")
            h = s[head:i]
            hs = " ".join(h.split())
            # a label `public:` etc. ends the header too
            hs = re.sub(r"^.*\b(public|private|protected)\s*:(?!:)", "", hs).strip()
            colon = init_list_colon(hs)
            if colon > 0 and re.search(r"\)\s*(noexcept\s*)?$", hs[:colon]) and re.search(r"[\w>]\s*$", hs):
                # a member's brace initialiser in a constructor's initialiser list: the header goes on
                i = close + 1
                continue
            name = function_name(hs)
            if name is None:
                if re.match(r"^(template\s*<.*>\s*)?(inline\s+)?namespace\b", hs) or re.match(r'^extern\s*"', hs):
                    walk(i + 1, close, scope)
                elif SCOPE.search(strip_template(hs)):
                    m = re.search(r"\b(?:class|struct|union)\s+(?:alignas\s*\([^)]*\)\s*)?(?:\[\[[^\]]*\]\]\s*)?"
                                  r"([A-Za-z_]\w*)", strip_template(hs))
                    walk(i + 1, close, scope + [m.group(1)] if m else scope)
                head = close + 1
                i = close + 1
                continue
            if "::" not in name and scope:
                name = "::".join(scope) + "::" + name
            found.append((name, line_of(i), line_of(close) - line_of(i) + 1))
            head = close + 1
            i = close + 1

    walk(0, len(s), [])
    return found


def keyed(path, funcs):
    """Allowlist keys: path:name, with @2, @3 ... for a name's later definitions in one file."""
    seen = {}
    out = []
    for name, line, length in funcs:
        seen[name] = seen.get(name, 0) + 1
        key = f"{path}:{name}" + (f"@{seen[name]}" if seen[name] > 1 else "")
        out.append((key, line, length))
    return out


def tree(top):
    for d in DIRS:
        for root, dirs, files in os.walk(os.path.join(top, d)):
            dirs[:] = sorted(x for x in dirs if x not in ("fixtures", "__pycache__"))
            for f in sorted(files):
                if f.endswith(EXTS):
                    p = os.path.join(root, f)
                    yield os.path.relpath(p, top).replace(os.sep, "/"), p


def read_allowlist(path):
    allowed = {}
    if not os.path.exists(path):
        return allowed
    for n, line in enumerate(open(path), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        key, _, length = line.rpartition(" ")
        if not key or not length.isdigit():
            raise SystemExit(f"{path}:{n}: not `path:function length`: {line}")
        allowed[key.strip()] = int(length)
    return allowed


def check(top, allowlist, limit, list_all):
    allowed = read_allowlist(allowlist)
    over = {}
    main_over = []
    count = 0
    for rel, p in tree(top):
        with open(p, encoding="utf-8", errors="replace") as f:
            funcs = keyed(rel, functions(f.read()))
        count += len(funcs)
        for key, line, length in funcs:
            if length > limit:
                over[key] = (line, length)
            # A program's main is its options and a call into the runner (issue 18): no allowlist.
            if rel.startswith("targets/") and key.endswith(":main") and length > MAIN_LIMIT:
                main_over.append(f"{rel}:{line}: main is {length} lines (limit {MAIN_LIMIT} for a program's main): "
                                 f"move its work into functions or host/app")
    fails = []
    notes = []
    for key, (line, length) in sorted(over.items(), key=lambda kv: -kv[1][1]):
        path = key.split(":", 1)[0]
        if key not in allowed:
            fails.append(f"{path}:{line}: {key.split(':', 1)[1]} is {length} lines (limit {limit}): split it")
        elif length > allowed[key]:
            fails.append(f"{path}:{line}: {key.split(':', 1)[1]} grew from {allowed[key]} to {length} lines "
                         f"(it is on the allowlist to shrink, not to grow)")
        elif length < allowed[key]:
            notes.append(f"note: {key} is down from {allowed[key]} to {length} lines: lower its entry")
    for key in sorted(allowed):
        if key not in over:
            notes.append(f"note: {key} is no longer over {limit} lines (or gone): remove its entry")
    if list_all:
        for key, (line, length) in sorted(over.items(), key=lambda kv: kv[0]):
            print(f"{key} {length}")
        return 0
    fails += main_over
    for x in notes:
        print(x)
    for x in fails:
        print(x)
    total = sum(allowed.values())
    summary = (f"{count} functions in {', '.join(DIRS)}; {len(over)} over {limit} lines; allowlist: {len(allowed)} "
               f"entries, {total} lines")
    if fails:
        print(f"function length: FAIL ({summary})")
        return 1
    print(f"function length: PASS ({summary})")
    return 0


def self_test(rules_dir):
    fx = os.path.join(rules_dir, "fixtures", "functions.cpp")
    text = open(fx).read()
    # expectations: `// expect NAME LENGTH` lines in the fixture
    want = sorted((m.group(1), int(m.group(2))) for m in re.finditer(r"//\s*expect\s+(\S+)\s+(\d+)", text))
    got = sorted((key.split(":", 1)[1], length) for key, _, length in keyed("f", functions(text)))
    if got != want:
        print("function length self-test: FAIL")
        print("  expected:", want)
        print("  found:   ", got)
        return 1
    print(f"function length self-test: PASS ({len(want)} functions found with their lengths, nothing else)")
    return 0


def main(argv):
    args = argv[1:]
    if args[:1] == ["--self-test"]:
        return self_test(args[1] if len(args) > 1 else os.path.dirname(os.path.abspath(__file__)))
    if args[:1] == ["--file"]:
        for p in args[1:]:
            for name, line, length in functions(open(p, encoding="utf-8", errors="replace").read()):
                print(f"{p}:{line}: {name} {length}")
        return 0
    if not args or args[0].startswith("-"):
        print(__doc__)
        return 2
    top = args[0]
    allowlist = os.path.join(os.path.dirname(os.path.abspath(__file__)), "function_length_allowlist.txt")
    limit = LIMIT
    list_all = False
    i = 1
    while i < len(args):
        if args[i] == "--allowlist":
            allowlist = args[i + 1]
            i += 2
        elif args[i] == "--limit":
            limit = int(args[i + 1])
            i += 2
        elif args[i] == "--list":
            list_all = True
            i += 1
        else:
            print(__doc__)
            return 2
    return check(top, allowlist, limit, list_all)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
