#!/usr/bin/env python3
"""The documentation's links (CTest "rules_doc_links", label unit): the README and docs/*.md stay
navigable as they are edited.

  - every relative link of README.md and docs/*.md names a file or directory that exists, and a
    `#anchor` names a heading of its target (GitHub's anchors: lower case, punctuation dropped,
    spaces to dashes);
  - every docs/*.md page is linked from the README;
  - the README starts with the two commands (setup + main job, setup + tests) before anything else.

Usage: doc_links_check.py SOURCE_DIR | --self-test     Exit 0 pass, 1 fail.
"""
import glob
import os
import re
import sys

LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def anchors(path):
    out = set()
    seen = {}
    fence = False
    for line in open(path, encoding="utf-8"):
        if line.startswith("```"):
            fence = not fence
        if fence or not line.startswith("#"):
            continue
        title = line.lstrip("#").strip()
        a = re.sub(r"[^\w\- ]", "", title.lower()).replace(" ", "-")
        n = seen.get(a, 0)
        seen[a] = n + 1
        out.add(a if n == 0 else f"{a}-{n}")
    return out


def links(path):
    text = open(path, encoding="utf-8").read()
    # links in code blocks are not links (blanked, lines kept)
    text = re.sub(r"```.*?```", lambda m: re.sub(r"[^\n]", " ", m.group(0)), text, flags=re.S)
    for m in LINK.finditer(text):
        yield 1 + text.count("\n", 0, m.start()), m.group(1)


def self_test():
    """A small tree with one defect of each kind: every one must be reported."""
    import contextlib
    import io
    import tempfile
    with tempfile.TemporaryDirectory() as top:
        os.makedirs(os.path.join(top, "docs"))
        with open(os.path.join(top, "README.md"), "w") as f:
            f.write("# t\n\n```sh\ntools/scripts/setup.sh && tools/scripts/run-main.sh\n```\n\n## Part one\n\n"
                    "[ok](docs/a.md) [ok](#part-one) [ok](docs/a.md#a-heading) [bad](docs/gone.md)\n"
                    "[bad](#no-such) [bad](docs/a.md#no-such)\n```sh\n[not a link](nowhere.md)\n```\n")
        with open(os.path.join(top, "docs", "a.md"), "w") as f:
            f.write("# A heading\n\n[ok](../README.md) [bad](b.md)\n")
        with open(os.path.join(top, "docs", "unlinked.md"), "w") as f:
            f.write("# Unlinked\n")
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            rc = main(["", top])
    got = [l for l in buf.getvalue().split("\n") if l and not l.startswith("doc links:")]
    want = ["README.md:9: link to docs/gone.md: no such file",
            "README.md:10: link to #no-such: no heading with that anchor in README.md",
            "README.md:10: link to docs/a.md#no-such: no heading with that anchor in docs/a.md",
            "docs/a.md:3: link to b.md: no such file",
            "README.md: does not link docs/unlinked.md",
            "README.md: `tools/scripts/setup.sh && tools/scripts/run-tests.sh` is not among the first lines "
            "(before the first section)"]
    if rc != 1 or sorted(got) != sorted(want):
        print("doc links self-test: FAIL")
        print("  expected:\n    " + "\n    ".join(want))
        print("  got:\n    " + "\n    ".join(got))
        return 1
    print(f"doc links self-test: PASS ({len(want)} defects planted, each reported, nothing else)")
    return 0


def main(argv):
    if len(argv) == 2 and argv[1] == "--self-test":
        return self_test()
    if len(argv) != 2:
        print(__doc__)
        return 2
    top = argv[1]
    readme = os.path.join(top, "README.md")
    pages = sorted(glob.glob(os.path.join(top, "docs", "*.md")))
    fails = []
    count = 0
    for f in [readme] + pages:
        rel = os.path.relpath(f, top)
        for line, target in links(f):
            if re.match(r"^[a-z]+:", target):
                continue  # http:, mailto: ...
            count += 1
            path, _, anchor = target.partition("#")
            dest = os.path.normpath(os.path.join(os.path.dirname(f), path)) if path else f
            if not os.path.exists(dest):
                fails.append(f"{rel}:{line}: link to {target}: no such file")
            elif anchor and dest.endswith(".md") and anchor not in anchors(dest):
                fails.append(f"{rel}:{line}: link to {target}: no heading with that anchor in {os.path.relpath(dest, top)}")
    linked = {os.path.normpath(os.path.join(top, t.partition("#")[0])) for _, t in links(readme)}
    for p in pages:
        if os.path.normpath(p) not in linked:
            fails.append(f"README.md: does not link {os.path.relpath(p, top)}")
    head = open(readme, encoding="utf-8").read().split("\n## ", 1)[0]
    for cmd in ("tools/scripts/setup.sh && tools/scripts/run-main.sh", "tools/scripts/setup.sh && tools/scripts/run-tests.sh"):
        if cmd not in head:
            fails.append(f"README.md: `{cmd}` is not among the first lines (before the first section)")
    for x in fails:
        print(x)
    verdict = "FAIL" if fails else "PASS"
    print(f"doc links: {verdict} ({count} relative links in README.md and {len(pages)} docs pages; "
          f"{len(fails)} problems)")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
