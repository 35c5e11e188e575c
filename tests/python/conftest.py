"""Shared fixtures of the Python tests: the faultpid binary and a way to run it."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def faultpid_bin():
    """Path of the release binary (scripts/test.sh builds it and sets FAULTPID_BIN)."""
    path = pathlib.Path(os.environ.get("FAULTPID_BIN", ROOT / "target" / "release" / "faultpid"))
    if not path.is_file():
        pytest.fail(f"faultpid binary not found at {path}: run `cargo build --release` first")
    return path


@pytest.fixture
def simulate(faultpid_bin, tmp_path):
    """Run `faultpid simulate ARGS --out DIR`; return (DIR, summary dict)."""

    def run(*args, name="run"):
        out = tmp_path / name
        subprocess.run(
            [str(faultpid_bin), "simulate", "--no-plots", *map(str, args), "--out", str(out)],
            check=True,
            capture_output=True,
            text=True,
        )
        return out, json.loads((out / "summary.json").read_text())

    return run
