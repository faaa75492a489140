#!/usr/bin/env python3
"""The pipefail rule (CTest "rules_pipefail", label unit): no pipeline in the tree whose reader can
exit before its writer has written everything.

Under `set -o pipefail` such a pipeline fails *sometimes*: `cmd | grep -q x` ends when grep finds x;
if cmd writes again after that it dies of SIGPIPE (exit 141) and the pipeline fails although x was
there (this is how `busybox --list | grep -qx insmod` failed CI). Deterministic alternatives: a
here-string (`grep -q x <<<"$(cmd)"`), a temporary file, or a reader that reads all of its input
(`awk '... && !n {print; n = 1}'` instead of `awk '... {print; exit}'`, `find ... -print -quit`
instead of `find | head -n 1`).

Looked at: every shell script (*.sh, a shell shebang, .ci/run, packaging/postinst) and the shell
heredocs in them; the sh/bash code blocks of README.md and docs/*.md; the string literals of C++,
Python and CMake files (commands handed to sh). A reader that can exit first: grep -q/-m/-l/-L,
head (but `head -n -N`), sed with a q/Q command, awk with `exit` outside its END block, read, a
`while` loop that breaks or exits, cmp, sort -c/-C, dd count=, and commands that read nothing (true,
:, echo, printf, sleep, test, exit).

Usage: pipefail_check.py SOURCE_DIR          check the tree
       pipefail_check.py --file F [F ...]    check these files (shell, markdown, C++, Python, CMake)
       pipefail_check.py --self-test DIR     the checker against its fixtures (DIR/fixtures)
Exit 0 clean, 1 findings (each as file:line: pipeline: why), 2 usage.
"""
import ast
import io
import os
import re
import sys
import tokenize

# ---------------------------------------------------------------------------------------------
# A small shell scanner: enough of the grammar to find every pipeline and its commands' words,
# including pipelines inside $(...), `...`, <(...), >(...) and double quotes.


class Command:
    def __init__(self):
        self.words = []  # unquoted text of each word
        self.line = 0  # line of the command's first character
        self.sep = None  # what ends it: '|' or None (any other separator)
        self.pattern = False  # a case pattern (`a|b)`), not a command


def scan(text, line0, out):
    """Splits `text` into commands; appends each command list (one per nesting level) to `out`."""
    cmds = []
    cur = Command()
    word = None  # list of characters, or None between words
    i = 0
    n = len(text)
    line = line0

    def end_word():
        nonlocal word
        if word is not None:
            if not cur.words:
                cur.line = word_line
            cur.words.append("".join(word))
        word = None

    def end_cmd(sep):
        nonlocal cur
        end_word()
        if cur.words or sep == "|":
            cur.sep = sep
            cmds.append(cur)
        elif cmds and cmds[-1].sep == "|" and sep is None:
            pass  # a newline right after a '|' continues the pipeline
        cur = Command()

    def skip_nested(j, open_ch, close_ch):
        """Index just past the close matching the open before j, respecting quotes."""
        depth = 1
        while j < n:
            c = text[j]
            if c == "\\":
                j += 2
                continue
            if c == "'":
                k = text.find("'", j + 1)
                j = n if k < 0 else k + 1
                continue
            if c == '"':
                j = skip_dquote(j + 1)
                continue
            if c == "#" and (j == 0 or text[j - 1] in " \t\n;(|&"):
                k = text.find("\n", j)
                j = n if k < 0 else k
                continue
            if c == open_ch:
                depth += 1
            elif c == close_ch:
                depth -= 1
                if depth == 0:
                    return j + 1
            j += 1
        return n

    def skip_dquote(j):
        """Index just past the closing double quote; scans $(...) inside it."""
        while j < n:
            c = text[j]
            if c == "\\":
                j += 2
                continue
            if c == '"':
                return j + 1
            if c == "$" and text.startswith("$((", j):
                j = skip_nested(j + 3, "(", ")")
                continue
            if c == "$" and j + 1 < n and text[j + 1] == "(":
                k = skip_nested(j + 2, "(", ")")
                scan(text[j + 2 : k - 1], line_at(j), out)
                j = k
                continue
            if c == "`":
                k = text.find("`", j + 1)
                k = n if k < 0 else k
                scan(text[j + 1 : k], line_at(j), out)
                j = k + 1
                continue
            j += 1
        return n

    def line_at(j):
        return line0 + text.count("\n", 0, j)

    word_line = line
    depth = 0
    while i < n:
        c = text[i]
        if c == "\\" and i + 1 < n:
            if text[i + 1] == "\n":
                end_word()
                i += 2
                continue
            if word is None:
                word, word_line = [], line_at(i)
            word.append(text[i + 1])
            i += 2
            continue
        if c == "'":
            k = text.find("'", i + 1)
            k = n if k < 0 else k
            if word is None:
                word, word_line = [], line_at(i)
            word.append(text[i + 1 : k])
            i = k + 1
            continue
        if c == '"':
            k = skip_dquote(i + 1)
            if word is None:
                word, word_line = [], line_at(i)
            word.append(text[i + 1 : k - 1])
            i = k
            continue
        if c == "$" and text.startswith("$((", i):
            k = skip_nested(i + 3, "(", ")")
            if word is None:
                word, word_line = [], line_at(i)
            word.append("$((...))")
            i = k
            continue
        if (c == "$" or c == "<" or c == ">") and i + 1 < n and text[i + 1] == "(" and (c == "$" or word is None):
            k = skip_nested(i + 2, "(", ")")
            scan(text[i + 2 : k - 1], line_at(i), out)
            if word is None:
                word, word_line = [], line_at(i)
            word.append("$(...)")
            i = k
            continue
        if c == "`":
            k = text.find("`", i + 1)
            k = n if k < 0 else k
            scan(text[i + 1 : k], line_at(i), out)
            if word is None:
                word, word_line = [], line_at(i)
            word.append("$(...)")
            i = k + 1
            continue
        if c == "#" and word is None:
            k = text.find("\n", i)
            i = n if k < 0 else k
            continue
        if c in " \t":
            end_word()
            i += 1
            continue
        if c == "\n":
            end_cmd(None)
            i += 1
            continue
        if c == "|":
            if text.startswith("||", i):
                end_cmd(None)
                i += 2
                continue
            end_cmd("|")
            i += 2 if text.startswith("|&", i) else 1
            continue
        if c in ";&":
            if c == "&" and word is not None and word and word[-1] in "<>":
                word.append(c)  # 2>&1, >&2
                i += 1
                continue
            if c == "&" and text.startswith("&>", i):
                end_word()
                word, word_line = ["&>"], line_at(i)
                i += 2
                continue
            end_cmd(None)
            i += 2 if text.startswith(c * 2, i) else 1
            continue
        if c == "(":
            depth += 1
            end_cmd(None)
            i += 1
            continue
        if c == ")":
            if depth == 0:  # no open parenthesis: the end of a case pattern such as `a|b)`
                cur.pattern = True
                j = len(cmds) - 1
                while j >= 0 and cmds[j].sep == "|":
                    cmds[j].pattern = True
                    j -= 1
            else:
                depth -= 1
            end_cmd(None)
            i += 1
            continue
        if c in "{}" and word is None and (i + 1 >= n or text[i + 1] in " \t\n;"):
            end_cmd(None)
            i += 1
            continue
        if word is None:
            word, word_line = [], line_at(i)
        word.append(c)
        i += 1
    end_cmd(None)
    out.append(cmds)


# ---------------------------------------------------------------------------------------------
# Which commands can stop reading before their input ends.

KEYWORDS = {"!", "if", "then", "else", "elif", "do", "while", "until", "time", "{", "(", "exec", "command", "builtin",
            "nice", "env", "sudo", "nohup", "stdbuf"}
READS_NOTHING = {"true", ":", "false", "echo", "printf", "sleep", "test", "[", "[[", "exit", "return", "kill", "cd"}


def strip_prefix(words):
    """The command's own words, without keywords, assignments and wrappers."""
    w = list(words)
    while w:
        if w[0] in KEYWORDS - {"while", "until"}:
            w.pop(0)
            continue
        if re.match(r"^[A-Za-z_][A-Za-z0-9_]*=", w[0]):
            w.pop(0)
            continue
        if w[0] == "timeout":
            w = w[1:]
            while w and w[0].startswith("-"):
                w.pop(0)
            if w:
                w.pop(0)  # the duration
            continue
        if w[0].startswith("stdbuf") or (w[0] in ("nice",) and len(w) > 1):
            w.pop(0)
            continue
        break
    return w


def grep_stops_early(args):
    takes_arg = set("efmABCdD")
    i = 0
    while i < len(args):
        a = args[i]
        if a == "--":
            break
        if a.startswith("--"):
            name = a[2:].split("=", 1)[0]
            if name in ("quiet", "silent", "max-count", "files-with-matches", "files-without-match"):
                return True
            if "=" not in a and name in ("regexp", "file", "max-count", "after-context", "before-context", "context"):
                i += 1
        elif a.startswith("-") and len(a) > 1:
            for k, ch in enumerate(a[1:]):
                if ch in "qlLm":
                    return True
                if ch in takes_arg:
                    if k == len(a) - 2:
                        i += 1
                    break
        i += 1
    return False


def head_stops_early(args):
    for k, a in enumerate(args):
        if a in ("-n", "--lines") and k + 1 < len(args) and args[k + 1].startswith("-"):
            return False  # all but the last N lines: reads everything
        if re.match(r"^(-n-|--lines=-)", a):
            return False
    return True


def sed_script_quits(script):
    """True when a sed script has a q or Q command (addresses and s/y arguments skipped)."""
    i, n = 0, len(script)

    def skip_delimited(j, d):
        while j < n and script[j] != d:
            j += 2 if script[j] == "\\" else 1
        return j + 1

    while i < n:
        c = script[i]
        if c in " \t\n;{}!":
            i += 1
            continue
        if c == "/":
            i = skip_delimited(i + 1, "/")
            continue
        if c == "\\" and i + 1 < n:
            i = skip_delimited(i + 2, script[i + 1])
            continue
        if c.isdigit() or c in "$,~+":
            i += 1
            continue
        if c in "qQ":
            return True
        if c in "sy" and i + 1 < n:
            d = script[i + 1]
            i = skip_delimited(i + 2, d)
            i = skip_delimited(i, d)
            while i < n and script[i] not in ";\n}":
                i += 1
            continue
        if c in "aic:bBtTrRwW":
            while i < n and script[i] not in ("\n" if c in "aic:" else ";\n}"):
                i += 1
            continue
        i += 1
    return False


def sed_stops_early(args):
    scripts = []
    i = 0
    while i < len(args):
        a = args[i]
        if a in ("-e", "--expression"):
            if i + 1 < len(args):
                scripts.append(args[i + 1])
            i += 2
            continue
        if a.startswith("--expression="):
            scripts.append(a.split("=", 1)[1])
        elif a in ("-f", "--file"):
            i += 2
            continue
        elif a.startswith("-") and len(a) > 1:
            pass
        elif not scripts:
            scripts.append(a)
            break
        i += 1
    return any(sed_script_quits(s) for s in scripts)


def awk_program_exits(prog):
    """`exit` outside END blocks (an exit in END comes after all input was read)."""
    out = []
    i, n = 0, len(prog)
    while i < n:
        m = re.compile(r"\bEND\s*\{").match(prog, i)
        if m and (i == 0 or not (prog[i - 1].isalnum() or prog[i - 1] == "_")):
            depth, j = 1, m.end()
            while j < n and depth:
                if prog[j] == "{":
                    depth += 1
                elif prog[j] == "}":
                    depth -= 1
                elif prog[j] == '"':
                    j += 1
                    while j < n and prog[j] != '"':
                        j += 2 if prog[j] == "\\" else 1
                j += 1
            i = j
            continue
        out.append(prog[i])
        i += 1
    return re.search(r"\bexit\b", "".join(out)) is not None


def awk_stops_early(args):
    i = 0
    while i < len(args):
        a = args[i]
        if a in ("-F", "-v", "-f"):
            if a == "-f":
                return False  # a program file: not looked at
            i += 2
            continue
        if a.startswith("-") and len(a) > 1 and not a.startswith("--"):
            i += 1
            continue
        if a == "--":
            i += 1
            continue
        return awk_program_exits(a)
    return False


def loop_stops_early(cmds, k):
    """A while/until loop read from a pipe: does its body break, exit or return?"""
    depth = 0
    for c in cmds[k:]:
        w = strip_prefix(c.words) if c.words else []
        for word in c.words:
            if word in ("while", "until", "for", "select"):
                depth += 1
            elif word == "done":
                depth -= 1
        if w and w[0] in ("break", "exit", "return"):
            return True
        if depth <= 0 and c is not cmds[k]:
            return False
    return False


def early_reader(cmds, k):
    """Why command k (the reader of a pipe) can exit before its input ends, or None."""
    words = strip_prefix(cmds[k].words)
    if not words:
        return None
    name = os.path.basename(words[0])
    args = words[1:]
    if name in ("while", "until"):
        return "a loop that can leave before its input ends" if loop_stops_early(cmds, k) else None
    if name in ("grep", "egrep", "fgrep", "zgrep") and grep_stops_early(args):
        return "grep stops at the first match (-q/-m/-l/-L)"
    if name == "head" and head_stops_early(args):
        return "head stops after its first lines/bytes"
    if name == "sed" and sed_stops_early(args):
        return "sed quits (q/Q)"
    if name in ("awk", "mawk", "gawk", "nawk") and awk_stops_early(args):
        return "awk exits before END"
    if name == "read":
        return "read takes one line"
    if name == "cmp":
        return "cmp stops at the first difference"
    if name == "sort" and any(re.match(r"^-[a-zA-Z]*[cC]", a) or a.startswith("--check") for a in args):
        return "sort -c stops at the first disorder"
    if name == "dd" and any(a.startswith("count=") for a in args):
        return "dd count= stops after its blocks"
    if name in READS_NOTHING:
        return f"{name} reads nothing"
    return None


def check_shell(text, line0=1):
    """Findings (line, pipeline text, why) in a piece of shell."""
    levels = []
    scan(text, line0, levels)
    found = []
    for cmds in levels:
        for k in range(1, len(cmds)):
            if cmds[k - 1].sep != "|" or cmds[k].pattern:
                continue
            why = early_reader(cmds, k)
            if why:
                j = k - 1
                while j > 0 and cmds[j - 1].sep == "|":
                    j -= 1
                shown = " | ".join(" ".join(c.words) for c in cmds[j : k + 1])
                found.append((cmds[k].line, shown, why))
    return sorted(found)


# ---------------------------------------------------------------------------------------------
# Where shell is: scripts (with their heredocs), markdown code blocks, string literals.

SHELL_SHEBANG = re.compile(r"^#!.*\b(ba|da|k|z)?sh\b")
HEREDOC = re.compile(r"(?<!<)<<(-?)\s*(['\"]?)([A-Za-z_][A-Za-z0-9_]*)\2")


def blank_heredocs(text):
    """The script with the bodies of non-shell heredocs blanked (line numbers kept)."""
    lines = text.split("\n")
    out = []
    i = 0
    while i < len(lines):
        line = lines[i]
        out.append(line)
        i += 1
        m = HEREDOC.search(line.split("#", 1)[0] if not line.lstrip().startswith("#") else "")
        if not m:
            continue
        strip_tabs, end = m.group(1) == "-", m.group(3)
        body_start = i
        while i < len(lines) and (lines[i].lstrip("\t") if strip_tabs else lines[i]) != end:
            i += 1
        body = lines[body_start:i]
        is_shell = bool(body) and SHELL_SHEBANG.match(body[0])
        out.extend(body if is_shell else [""] * len(body))
        if i < len(lines):
            out.append("")  # the terminator
            i += 1
    return "\n".join(out)


def shell_of_markdown(text):
    out = []
    lang = None
    for line in text.split("\n"):
        if line.startswith("```"):
            lang = None if lang is not None else line[3:].strip() or ""
            out.append("")
            continue
        out.append(line if lang in ("sh", "bash", "shell", "console") else "")
    return "\n".join(out)


def cpp_literals(text):
    """(line, text) of each run of adjacent C++ string literals, comments skipped."""
    lits = []
    i, n = 0, len(text)
    run, run_line, last_end = None, 0, -1
    while i < n:
        if text.startswith("//", i):
            i = text.find("\n", i)
            i = n if i < 0 else i
            continue
        if text.startswith("/*", i):
            i = text.find("*/", i + 2)
            i = n if i < 0 else i + 2
            continue
        if text[i] == "'":
            j = i + 1
            while j < n and text[j] != "'" and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            i = j + 1
            continue
        m = re.compile(r'R"([^(\s]*)\(').match(text, i)
        if m:
            end = text.find(")" + m.group(1) + '"', m.end())
            end = n if end < 0 else end
            body = text[m.end() : end]
            lits.append((1 + text.count("\n", 0, i), body))
            i = end + len(m.group(1)) + 2
            continue
        if text[i] == '"':
            j = i + 1
            buf = []
            while j < n and text[j] != '"' and text[j] != "\n":
                if text[j] == "\\" and j + 1 < n:
                    buf.append({"n": "\n", "t": "\t"}.get(text[j + 1], text[j + 1]))
                    j += 2
                    continue
                buf.append(text[j])
                j += 1
            s = "".join(buf)
            if run is not None and text[last_end:i].strip() == "":
                run += s
            else:
                if run is not None:
                    lits.append((run_line, run))
                run, run_line = s, 1 + text.count("\n", 0, i)
            last_end = j + 1
            i = j + 1
            continue
        i += 1
    if run is not None:
        lits.append((run_line, run))
    return lits


def python_literals(text):
    lits = []
    try:
        for tok in tokenize.generate_tokens(io.StringIO(text).readline):
            if tok.type == tokenize.STRING:
                try:
                    v = ast.literal_eval(tok.string)
                except (ValueError, SyntaxError):
                    continue
                if isinstance(v, str):
                    lits.append((tok.start[0], v))
    except (tokenize.TokenError, IndentationError, SyntaxError):
        pass
    return lits


def cmake_literals(text):
    lits = []
    for m in re.finditer(r'"((?:[^"\\]|\\.)*)"', text):
        lits.append((1 + text.count("\n", 0, m.start()), m.group(1)))
    return lits


def kind_of(path):
    base = os.path.basename(path)
    if base.endswith((".sh", ".bash")) or base in ("run", "postinst", "prerm", "postrm", "preinst"):
        return "shell"
    if base.endswith(".md"):
        return "markdown"
    if base.endswith((".cpp", ".hpp", ".h", ".cc", ".c", ".inc")):
        return "cpp"
    if base.endswith(".py"):
        return "python"
    if base == "CMakeLists.txt" or base.endswith((".cmake", ".cmake.in")):
        return "cmake"
    try:
        with open(path, "rb") as f:
            first = f.readline(200).decode("utf-8", "replace")
    except OSError:
        return None
    return "shell" if SHELL_SHEBANG.match(first) else None


def check_file(path):
    kind = kind_of(path)
    if kind is None:
        return []
    with open(path, encoding="utf-8", errors="replace") as f:
        text = f.read()
    if kind == "shell":
        return check_shell(blank_heredocs(text))
    if kind == "markdown":
        return check_shell(shell_of_markdown(text))
    lits = {"cpp": cpp_literals, "python": python_literals, "cmake": cmake_literals}[kind](text)
    found = []
    for line, s in lits:
        if "|" in s:
            found += check_shell(s, line)
    return found


SKIP_DIRS = {".git", "out", "__pycache__", "node_modules"}
SKIP_PATHS = {"tests/rules/fixtures",  # the checker's own bad examples
              "tests/rules/pipefail_check.py"}  # its docstring and self-test show the pattern


def tree_files(top):
    for d, dirs, files in os.walk(top):
        rel = os.path.relpath(d, top)
        keep = []
        for x in sorted(dirs):
            p = os.path.join(d, x)
            if x in SKIP_DIRS or (rel == "." and x.startswith("build")) or os.path.normpath(os.path.join(rel, x)) in SKIP_PATHS:
                continue
            if os.path.exists(os.path.join(p, "CMakeCache.txt")) or os.path.exists(os.path.join(p, "pyvenv.cfg")):
                continue
            keep.append(x)
        dirs[:] = keep
        for f in sorted(files):
            p = os.path.join(d, f)
            if os.path.isfile(p) and not os.path.islink(p) and os.path.relpath(p, top) not in SKIP_PATHS:
                yield p


def report(paths, top):
    total = 0
    checked = 0
    for p in paths:
        found = check_file(p)
        checked += kind_of(p) is not None
        for line, shown, why in found:
            print(f"{os.path.relpath(p, top)}:{line}: `{shown}`: {why}")
        total += len(found)
    return total, checked


def self_test(rules_dir):
    fx = os.path.join(rules_dir, "fixtures")
    bad = os.path.join(fx, "pipefail-bad.sh")
    good = os.path.join(fx, "pipefail-good.sh")
    ok = True
    with open(bad) as f:
        expected = sorted(i + 1 for i, line in enumerate(f) if line.rstrip().endswith("# BAD"))
    got = sorted({line for line, _, _ in check_shell(blank_heredocs(open(bad).read()))})
    if got != expected:
        ok = False
        print(f"pipefail self-test: FAIL: bad fixture: expected findings at lines {expected}, got {got}")
    found = check_shell(blank_heredocs(open(good).read()))
    if found:
        ok = False
        for line, shown, why in found:
            print(f"pipefail self-test: FAIL: good fixture line {line}: `{shown}` flagged ({why})")
    for kind, text, want in (("markdown", "x\n```sh\nls | head -1\n```\n```\nls | head -1\n```\n", 1),
                             ("cpp", 'run("a " "| grep -q b"); // "c | head"\n', 1),
                             ("python", 'x = "cat f | sed -n 1p"\ny = "cat f | sed 1q"\n', 1)):
        if kind == "markdown":
            n = len(check_shell(shell_of_markdown(text)))
        else:
            lits = cpp_literals(text) if kind == "cpp" else python_literals(text)
            n = sum(len(check_shell(s, line)) for line, s in lits if "|" in s)
        if n != want:
            ok = False
            print(f"pipefail self-test: FAIL: {kind} snippet: {n} findings, expected {want}")
    if ok:
        print(f"pipefail self-test: PASS ({len(expected)} bad pipelines found, none in the good fixture)")
    return 0 if ok else 1


def main(argv):
    if len(argv) >= 2 and argv[1] == "--self-test":
        return self_test(argv[2] if len(argv) > 2 else os.path.dirname(os.path.abspath(__file__)))
    if len(argv) >= 3 and argv[1] == "--file":
        total, checked = report(argv[2:], os.getcwd())
    elif len(argv) == 2:
        top = argv[1]
        total, checked = report(list(tree_files(top)), top)
    else:
        print(__doc__)
        return 2
    if total:
        print(f"pipefail check: FAIL ({total} pipelines whose reader can exit before its writer, which then dies of "
              "SIGPIPE under pipefail: use a here-string, a temporary file, or a reader that reads everything)")
        return 1
    print(f"pipefail check: PASS ({checked} files looked at (scripts, markdown, C++, Python, CMake): no pipeline whose reader can exit first)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
