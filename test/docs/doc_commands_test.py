#!/usr/bin/python3
"""The shell blocks of the documentation run, and print what the page says they print.

A fenced ```sh block right after a line `<!-- doc-test -->` is run with bash (-e, -o pipefail), in
the page's order, in one scratch folder per page (so a tutorial's steps build on each other),
where `build` links to the build folder and `scenarios` to the repository's. A fenced ```text
block right after `<!-- doc-output -->` quotes the output (stdout and stderr) of the block before
it: each of its lines but `...` must be a whole line of that output, in the same order.
Usage: doc_commands_test.py --build DIR PAGE.md ...   (exit 1 on the first failing page)
"""
import argparse
import os
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
FENCE = re.compile(r"^```(\w*)\s*$")


def blocks(page):
    """[(kind, line, text)]: kind 'run' or 'output', from the marked fences of the page."""
    lines = page.read_text(encoding="utf-8").split("\n")
    found, i = [], 0
    while i < len(lines):
        mark = lines[i].strip()
        if mark in ("<!-- doc-test -->", "<!-- doc-output -->"):
            kind = "run" if mark == "<!-- doc-test -->" else "output"
            want = "sh" if kind == "run" else "text"
            m = FENCE.match(lines[i + 1]) if i + 1 < len(lines) else None
            if not m or m.group(1) != want:
                sys.exit(f"{page}:{i + 1}: {mark} must be followed by a ```{want} block")
            end = i + 2
            while end < len(lines) and not lines[end].startswith("```"):
                end += 1
            if end == len(lines):
                sys.exit(f"{page}:{i + 2}: the block is not closed")
            found.append((kind, i + 3, "\n".join(lines[i + 2:end])))
            i = end
        i += 1
    return found


def check_page(page, build):
    runs = 0
    with tempfile.TemporaryDirectory(prefix="doc_commands.") as tmp:
        os.symlink(build.resolve(), pathlib.Path(tmp) / "build")
        os.symlink(ROOT / "scenarios", pathlib.Path(tmp) / "scenarios")
        output = None
        for kind, line, text in blocks(page):
            if kind == "run":
                p = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", text], cwd=tmp,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                output = p.stdout
                runs += 1
                if p.returncode != 0:
                    print(f"FAIL {page}:{line}: the block exited {p.returncode}; its output:\n{output}")
                    return False
                continue
            if output is None:
                print(f"FAIL {page}:{line}: a quoted output with no block run before it")
                return False
            got = output.split("\n")
            at = 0
            for want in text.split("\n"):
                if want.strip() == "...":
                    continue
                while at < len(got) and got[at].rstrip() != want.rstrip():
                    at += 1
                if at == len(got):
                    print(f"FAIL {page}:{line}: not in the output of the block before (in order):\n"
                          f"  {want}\nthe output:\n{output}")
                    return False
                at += 1
    print(f"ok: {page.relative_to(ROOT)}: {runs} blocks run, their quoted outputs match")
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", type=pathlib.Path, required=True)
    ap.add_argument("pages", nargs="+", type=pathlib.Path)
    a = ap.parse_args()
    ok = True
    for page in a.pages:
        page = page if page.is_absolute() else ROOT / page
        if not blocks(page):
            print(f"FAIL {page}: no <!-- doc-test --> block")
            ok = False
            continue
        ok = check_page(page, a.build) and ok
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
