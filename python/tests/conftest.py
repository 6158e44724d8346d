"""Shared fixtures: the repository's paths and the `evoi` command line to compare against."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "domains"


def evoi_bin():
    """The `evoi` binary: EVOI_BIN, or the workspace's debug build."""
    path = Path(os.environ.get("EVOI_BIN", ROOT / "target" / "debug" / "evoi"))
    if path.exists():
        return path
    if os.environ.get("CI") == "true":
        pytest.fail(f"{path} is missing: run `cargo build -p evoi-cli` (cargo xtask test does)")
    pytest.skip(f"{path} is missing: run `cargo build -p evoi-cli` to compare with the command line")


@pytest.fixture(scope="session")
def cli():
    """Runs `evoi ARGS` and returns its JSON output (or its text, with json_out=False)."""
    binary = evoi_bin()

    def run(*args, json_out=True):
        out = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout) if json_out else out.stdout

    return run
