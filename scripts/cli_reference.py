#!/usr/bin/env python3
"""Writes docs/cli.md, the command-line reference, from the tool's own --help texts, or checks it.

    python3 scripts/cli_reference.py [--cli build/cpmsim] [--check]

The page is the --help of `cpmsim` and of each subcommand it lists, in its order, with the
program's path written as `cpmsim`. With --check nothing is written: the page is compared with
what the tool prints (the test `cli_reference`, label docs), so that the reference cannot drift
from the options the tool takes.
"""
import argparse
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGE = os.path.join(ROOT, "docs", "cli.md")

HEAD = """# Command-line reference

Every command of `cpmsim` and its options, as `cpmsim COMMAND --help` prints them. This page is
generated: `python3 scripts/cli_reference.py` writes it from the tool, and the test
`cli_reference` fails when it differs from what the tool prints. What the commands compute and
their outputs are in [outputs.md](outputs.md) and the pages the [README](../README.md) links to.

"""


def usage_line(line):
    # "Usage: ./build/cpmsim [OPTIONS] ..." -> "Usage: cpmsim [OPTIONS] ..."
    parts = line.split(" ", 2)
    return "Usage: cpmsim" + (" " + parts[2] if len(parts) > 2 else "")


def page(cli):
    top = subprocess.run([cli, "--help"], capture_output=True, text=True, check=True).stdout
    commands = []
    listing = False
    for line in top.split("\n"):
        if line.startswith("Subcommands:"):
            listing = True
        elif listing and line.startswith("  ") and line.strip():
            commands.append(line.split()[0])
    if not commands:
        sys.exit("cli_reference: `cpmsim --help` lists no subcommands")

    def clean(text):
        return "\n".join(usage_line(l) if l.startswith("Usage: ") else l.rstrip()
                         for l in text.rstrip("\n").split("\n"))

    out = HEAD
    out += "Commands: " + ", ".join(f"[`{c}`](#{c})" for c in commands) + ".\n\n"
    out += "## cpmsim\n\n```\n" + clean(top) + "\n```\n"
    for c in commands:
        r = subprocess.run([cli, c, "--help"], capture_output=True, text=True, check=False)
        if r.returncode != 0:
            sys.exit(f"cli_reference: cpmsim {c} --help exited {r.returncode}: {r.stderr}")
        out += f"\n## {c}\n\n```\n" + clean(r.stdout) + "\n```\n"
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cli", default=os.path.join(ROOT, "build", "cpmsim"))
    ap.add_argument("--check", action="store_true", help="compare docs/cli.md with the tool, write nothing")
    a = ap.parse_args()
    want = page(a.cli)
    if a.check:
        have = open(PAGE).read() if os.path.exists(PAGE) else ""
        if have != want:
            import difflib
            diff = difflib.unified_diff(have.split("\n"), want.split("\n"), "docs/cli.md", "the tool's --help", lineterm="", n=1)
            sys.stdout.write("\n".join(list(diff)[:40]) + "\n")
            print("cli_reference: docs/cli.md differs from the tool's --help; "
                  "python3 scripts/cli_reference.py --cli build/cpmsim rewrites it")
            return 1
        print(f"cli_reference: docs/cli.md matches the tool ({want.count('## ') - 1} commands)")
        return 0
    with open(PAGE, "w") as f:
        f.write(want)
    print(f"cli_reference: wrote {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
