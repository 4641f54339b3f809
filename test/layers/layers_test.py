#!/usr/bin/env python3
"""The layers of the tree (docs/architecture.md, "Layers"): no file includes a later layer.

The order is the fenced block ```layers of docs/architecture.md, lowest first, one layer a line:
"NAME" is the folder include/cpmsim/NAME/ with src/NAME/, "NAME: PATH ..." lists its files or
folders (paths from the repository root). A file of include/cpmsim/ or src/ may include (with
#include "cpmsim/...", or a path relative to its own folder) only files of its own layer or of
earlier ones. The top layer (app, the Python bindings, the umbrella header) may include any.
A file of a folder the block does not place fails too, so that a new folder is given a room.

Usage: layers_test.py REPO_ROOT. Before it checks the tree, it checks itself on a small made-up
tree with an include that climbs, which it must report (so the check can fail).
"""
import os
import re
import sys
import tempfile

INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.M)
SOURCE_SUFFIXES = (".hpp", ".cpp", ".h", ".cc")


def read_layers(root):
    """[(name, [paths])] from the ```layers block, lowest first."""
    doc = os.path.join(root, "docs", "architecture.md")
    text = open(doc, encoding="utf-8").read()
    m = re.search(r"^```layers\n(.*?)^```", text, re.M | re.S)
    if not m:
        raise SystemExit(f"{doc}: no ```layers block")
    layers = []
    for line in m.group(1).splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        if ":" in line:
            name, paths = line.split(":", 1)
            layers.append((name.strip(), paths.split()))
        else:
            layers.append((line, [f"include/cpmsim/{line}", f"src/{line}"]))
    return layers


def layer_of(path, layers):
    """The index of the layer holding the repository path, or None."""
    best = None
    for i, (_, paths) in enumerate(layers):
        for p in paths:
            if path == p or path.startswith(p.rstrip("/") + "/"):
                if best is None or len(p) > best[1]:
                    best = (i, len(p))
    return None if best is None else best[0]


def checked_files(root):
    for top in ("include/cpmsim", "src"):
        for d, _, files in os.walk(os.path.join(root, top)):
            for f in sorted(files):
                if f.endswith(SOURCE_SUFFIXES):
                    yield os.path.relpath(os.path.join(d, f), root).replace(os.sep, "/")


def violations(root):
    layers = read_layers(root)
    names = [n for n, _ in layers]
    out = []
    for path in checked_files(root):
        own = layer_of(path, layers)
        if own is None:
            out.append(f"{path}: in no layer of docs/architecture.md")
            continue
        text = open(os.path.join(root, path), encoding="utf-8").read()
        for m in INCLUDE.finditer(text):
            inc = m.group(1)
            line = text.count("\n", 0, m.start()) + 1
            if inc.startswith("cpmsim/"):
                target = "include/" + inc
            else:
                target = os.path.normpath(os.path.join(os.path.dirname(path), inc)).replace(os.sep, "/")
            if not os.path.exists(os.path.join(root, target)):
                continue  # a generated or a third-party header
            there = layer_of(target, layers)
            if there is None:
                out.append(f"{path}:{line}: includes {inc}, in no layer")
            elif there > own:
                out.append(f"{path}:{line}: includes {inc}: layer {names[own]} may not include "
                           f"the later layer {names[there]}")
    return out


def self_check():
    """The check on a made-up tree: a sim header including a study header must be reported."""
    with tempfile.TemporaryDirectory() as d:
        def write(rel, text):
            p = os.path.join(d, rel)
            os.makedirs(os.path.dirname(p), exist_ok=True)
            open(p, "w").write(text)
        write("docs/architecture.md", "```layers\nbase: include/cpmsim/error.hpp\nsim\nstudy\n```\n")
        write("include/cpmsim/error.hpp", "#pragma once\n")
        write("include/cpmsim/study/batch.hpp", '#include "cpmsim/sim/loop.hpp"\n')
        write("include/cpmsim/sim/loop.hpp", '#include "cpmsim/error.hpp"\n#include "cpmsim/study/batch.hpp"\n')
        write("src/sim/loop.cpp", '#include "cpmsim/sim/loop.hpp"\n#include "private.hpp"\n')
        write("src/sim/private.hpp", "#pragma once\n")
        write("src/extra/x.cpp", "\n")
        got = violations(d)
        want = ["include/cpmsim/sim/loop.hpp:2: includes cpmsim/study/batch.hpp: layer sim may not "
                "include the later layer study",
                "src/extra/x.cpp: in no layer of docs/architecture.md"]
        if sorted(got) != sorted(want):
            raise SystemExit(f"layers_test: the self-check found {got}, expected {want}")


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: layers_test.py REPO_ROOT")
    self_check()
    root = sys.argv[1]
    found = violations(root)
    for v in found:
        print(v)
    n = sum(1 for _ in checked_files(root))
    if found:
        print(f"layers_test: {len(found)} include(s) against the layers of docs/architecture.md")
        return 1
    print(f"layers_test: {n} files, every include within its layer or below")
    return 0


if __name__ == "__main__":
    sys.exit(main())
