#!/usr/bin/python3
"""The figures of the README and docs/ that a script can count, so that none is typed by hand.

Each such figure stands in the Markdown source as <!--fig:NAME-->VALUE<!--/fig--> (the comments
do not render). This script derives every NAME from the repository and, where a build folder is
given, from its CTest list, then:
  --check   exits 1 listing each figure whose VALUE differs from the derived one, or whose NAME
            it does not know, each link to a file that does not exist, and a README longer than
            a front page (the ctest `readme_figures`, label docs);
  --update  rewrites the VALUEs in place;
  (neither) prints NAME = VALUE for every figure it can derive.
Usage: readme_figures.py [--check | --update] [--build DIR] [FILE.md ...]
       (default: README.md and every docs/*.md)
"""
import argparse
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
FIGURE = re.compile(r"<!--fig:([a-z0-9_]+)-->(.*?)<!--/fig-->")
# A Markdown link or image to a file of the repository: ](path) or ](path#anchor).
LINK = re.compile(r"\]\(([^)\s#]+)(?:#[^)]*)?\)")


def ctest_count(build, *args):
    """The number of tests `ctest -N ARGS` lists in the build folder."""
    out = subprocess.run(["ctest", "-N", *args], cwd=build, check=True, capture_output=True,
                         text=True).stdout
    m = re.search(r"^Total Tests: (\d+)$", out, re.M)
    if not m:
        sys.exit(f"readme_figures: no 'Total Tests' in the output of ctest -N {' '.join(args)} in {build}")
    return int(m.group(1))


# The libraries and the tool: what the main job builds (scripts/run-paper.sh builds --target
# cpmsim_cli).
MAIN_JOB_TARGETS = ("cpmsim_core", "cpmsim", "cpmsim_mujoco", "cpmsim_cli")
OBJECT_RULE = re.compile(r"^[^ #]+\.o: (\S+\.(?:cpp|cc|cxx))$", re.M)


def compiled_files(build):
    """Translation units per target of the build's current configuration (Make generator: each
    target folder of CMakeFiles/TargetDirectories.txt has a build.make with one rule
    'X.o: SOURCE' per file)."""
    listing = build / "CMakeFiles" / "TargetDirectories.txt"
    if not listing.is_file():
        sys.exit(f"readme_figures: {listing} is missing (configure {build} with the Make generator)")
    files = {}
    for line in listing.read_text().split():
        make = pathlib.Path(line) / "build.make"
        if make.is_file():
            files[pathlib.Path(line).name[: -len(".dir")]] = len(OBJECT_RULE.findall(make.read_text()))
    return files


def project_version():
    m = re.search(r"^project\(cpmsim VERSION (\S+)", (ROOT / "CMakeLists.txt").read_text(), re.M)
    if not m:
        sys.exit("readme_figures: no 'project(cpmsim VERSION ...' in CMakeLists.txt")
    return m.group(1)


# The README is a front page: at most this many lines (the rest lives in docs/).
README_MAX_LINES = 300


def derive(build):
    files = lambda folder, pattern="*": sorted(p for p in (ROOT / folder).glob(pattern) if p.is_file())
    figs = {
        # Every case of the bad-input table of test/io/scenario_test.cpp is a seed
        # fuzz/corpus/bad_<name>.toml and every such seed a case
        # (BadScenarioTable.EveryCaseIsAFuzzSeed checks both ways).
        "bad_input_cases": len(files("fuzz/corpus", "bad_*.toml")),
        # The fuzzer's seeds, as scripts/fuzz.sh passes them: fuzz/corpus/ and scenarios/.
        "fuzz_seeds": len(files("fuzz/corpus")) + len(files("scenarios")),
        "scenarios": len(files("scenarios", "*.toml")),
        # The project's version, as project() in CMakeLists.txt declares it (cpmsim --version).
        "version": project_version(),
    }
    if build is not None:
        figs.update({
            "tests": ctest_count(build),
            # What a CI run sanitizes: the label sanitize but the heavy programs
            # (sanitize_heavy: test/unit/CMakeLists.txt), which only sanitize.sh --all builds.
            "tests_sanitize": ctest_count(build, "-L", "sanitize") - ctest_count(build, "-L", "sanitize_heavy"),
            "tests_unit": ctest_count(build, "-L", "unit"),
            "tests_release_only": ctest_count(build) - ctest_count(build, "-L", "sanitize")
                                  + ctest_count(build, "-L", "sanitize_heavy"),
            # test/sim/robustness_test.cpp's table of edge scenarios.
            "edge_scenarios": ctest_count(build, "-R", r"^Table/EdgeScenario\."),
        })
        # The size of the report `cpmsim table3 --report` writes with this build.
        with tempfile.TemporaryDirectory() as tmp:
            page = pathlib.Path(tmp) / "table3.html"
            subprocess.run([str(build / "cpmsim"), "table3", "--report", str(page)], check=True,
                           capture_output=True)
            figs["report_bytes_table3"] = page.stat().st_size
        files = compiled_files(build)
        figs["files_all"] = sum(files.values())
        figs["files_main_job"] = sum(files.get(t, 0) for t in MAIN_JOB_TARGETS)
    return {k: v if isinstance(v, str) else f"{v:,}" for k, v in figs.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true")
    mode.add_argument("--update", action="store_true")
    ap.add_argument("--build", type=pathlib.Path, help="a configured build folder (its ctest list)")
    ap.add_argument("files", nargs="*", type=pathlib.Path)
    a = ap.parse_args()
    figs = derive(a.build)
    if not (a.check or a.update):
        for k, v in figs.items():
            print(f"{k} = {v}")
        return 0
    wrong = []
    readme_lines = (ROOT / "README.md").read_text(encoding="utf-8").count("\n")
    if readme_lines > README_MAX_LINES:
        wrong.append(f"README.md has {readme_lines} lines, more than the {README_MAX_LINES} of a front "
                     "page: move the detail to docs/")
    for path in a.files or [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = path.read_text(encoding="utf-8")
        for m in LINK.finditer(text):
            target = m.group(1)
            if re.match(r"^[a-z]+:", target):
                continue  # http:, https:, mailto:
            if not (path.parent / target).exists():
                line = text.count("\n", 0, m.start()) + 1
                wrong.append(f"{path}:{line}: the link to {target} leads to no file")
        for m in FIGURE.finditer(text):
            name, value = m.group(1), m.group(2)
            line = text.count("\n", 0, m.start()) + 1
            if name not in figs:
                wrong.append(f"{path}:{line}: figure '{name}' is unknown (known: {', '.join(figs)};"
                             " the ctest figures need --build)")
            elif value != figs[name]:
                wrong.append(f"{path}:{line}: {name} = {value}, derived {figs[name]}")
        if a.update:
            new = FIGURE.sub(lambda m: f"<!--fig:{m.group(1)}-->{figs.get(m.group(1), m.group(2))}<!--/fig-->", text)
            if new != text:
                path.write_text(new, encoding="utf-8")
                print(f"readme_figures: updated {path}")
    if a.check:
        for w in wrong:
            print(w, file=sys.stderr)
        if wrong:
            print(f"readme_figures: {len(wrong)} figure(s) differ; python3 scripts/readme_figures.py "
                  "--update --build build", file=sys.stderr)
            return 1
        print("readme_figures: every figure matches")
    return 0


if __name__ == "__main__":
    sys.exit(main())
