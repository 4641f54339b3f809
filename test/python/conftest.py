"""Shared fixtures of the Python tests: the CLI (the oracle of the JSON numbers) and the tree."""
import json
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("CPMSIM_SOURCE_DIR", pathlib.Path(__file__).parents[2]))


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def cli_json(tmp_path_factory):
    """Runs `cpmsim ARGS --json FILE` and returns the parsed JSON (skips without the CLI)."""
    cli = os.environ.get("CPMSIM_CLI")
    if not cli:
        pytest.skip("CPMSIM_CLI is not set (the tests under ctest set it)")

    def run(*args):
        out = tmp_path_factory.mktemp("cli") / "out.json"
        subprocess.run([cli, *args, "--json", str(out)], check=False, cwd=SOURCE_DIR,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(out) as f:
            d = json.load(f)
        # The CLI's files also record what made them (tool_version, command: docs/outputs.md, "JSON and
        # CSV outputs"); the Python objects are their content.
        assert isinstance(d.pop("tool_version"), str) and d.pop("command").startswith("cpmsim ")
        return d

    return run
