#!/usr/bin/env python3
"""Writes the key tables of docs/scenario.md from the reader's own table, or checks them.

    python3 scripts/scenario_reference.py [--cli build/cpmsim] [--check]

The tables between the lines `<!-- keys:begin -->` and `<!-- keys:end -->` of docs/scenario.md
are `cpmsim keys --json`'s rows (include/cpmsim/io/scenario_keys.hpp: the list the reader takes
its keys from), one table per section of the file. With --check nothing is written: the page is
compared with what the tool prints (the test `scenario_reference`, label docs), so that the
reference cannot drift from the keys, units and defaults the reader has; the test
ScenarioKeys.* (test/io/scenario_keys_test.cpp) holds the reader to that table.
"""
import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGE = os.path.join(ROOT, "docs", "scenario.md")
BEGIN, END = "<!-- keys:begin -->", "<!-- keys:end -->"


def cell(text):
    return text.replace("|", "\\|") if text else ""


def tables(cli):
    out = subprocess.run([cli, "keys", "--json", "-"], capture_output=True, text=True, check=True)
    keys = json.loads(out.stdout)["keys"]
    sections = [k for k in keys if "." not in k["key"]]
    lines = ["", "Generated from `cpmsim keys` (`python3 scripts/scenario_reference.py`); \"applies to\"",
             "names the variants (trajectory types, laws, friction models) a key belongs to, every",
             "one when empty. A default in `code` is the value the reader takes when the key is",
             "absent; one in words depends on other keys.", ""]
    for s in sections:
        name = s["key"]
        rows = [k for k in keys if k["key"].startswith(name + ".")]
        lines.append(f"### [{name}]")
        lines.append("")
        default = f" Default: {s['default']}." if s["default"] else ""
        lines.append(f"{s['meaning'][0].upper()}{s['meaning'][1:]}.{default}")
        lines.append("")
        lines.append("| key | applies to | type | unit | default | range | meaning |")
        lines.append("| --- | --- | --- | --- | --- | --- | --- |")
        for k in rows:
            key = k["key"][len(name) + 1:]
            if k["key"] == "uncertainty.KEY":
                key = '"KEY"'
            default = f"`{k['default']}`" if k["default_is_value"] else cell(k["default"])
            lines.append(f"| `{key}` | {cell(' '.join(k['when']))} | {cell(k['type'])} | "
                         f"{cell(k['unit'])} | {default} | {cell(k['range'])} | {cell(k['meaning'])} |")
        lines.append("")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", default=os.path.join(ROOT, "build", "cpmsim"))
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    text = open(PAGE, encoding="utf-8").read()
    if BEGIN not in text or END not in text:
        sys.exit(f"scenario_reference: {PAGE} has no {BEGIN} ... {END} block")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    new = head + BEGIN + "\n" + tables(a.cli) + "\n" + END + tail
    if a.check:
        if new != text:
            print("scenario_reference: docs/scenario.md's key tables differ from `cpmsim keys`; run "
                  "python3 scripts/scenario_reference.py --cli build/cpmsim", file=sys.stderr)
            return 1
        print("scenario_reference: docs/scenario.md is the reader's table")
        return 0
    if new != text:
        open(PAGE, "w", encoding="utf-8").write(new)
        print(f"scenario_reference: wrote {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
