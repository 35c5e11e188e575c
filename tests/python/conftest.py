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


@pytest.fixture(scope="session")
def fmu_dir(faultpid_bin, tmp_path_factory):
    """Directory with faultpid_plant.fmu, faultpid_pid.fmu and faultpid_faults.fmu.

    scripts/test.sh builds them once (`faultpid fmu build`) and sets FAULTPID_FMU_DIR; otherwise
    the fixture builds them here (once per session)."""
    given = os.environ.get("FAULTPID_FMU_DIR")
    if given:
        path = pathlib.Path(given)
        if not all((path / f"{m}.fmu").is_file() for m in ("faultpid_plant", "faultpid_pid", "faultpid_faults")):
            pytest.fail(f"FAULTPID_FMU_DIR={given} does not hold the three FMUs")
        return path
    out = tmp_path_factory.mktemp("fmus")
    subprocess.run([str(faultpid_bin), "fmu", "build", "--out", str(out)], check=True)
    return out


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir):
    return fmu_dir / "faultpid_plant.fmu"


@pytest.fixture(scope="session")
def pid_fmu(fmu_dir):
    return fmu_dir / "faultpid_pid.fmu"


@pytest.fixture
def reference(faultpid_bin, tmp_path):
    """Run `faultpid fmu reference --scheme S ARGS`; return the CSV as a numpy structured array."""
    from fmpy.util import read_csv

    counter = iter(range(1000))

    def run(scheme, *args):
        out = tmp_path / f"reference-{scheme}-{next(counter)}.csv"
        subprocess.run(
            [str(faultpid_bin), "fmu", "reference", "--scheme", scheme, *map(str, args), "--out", str(out)],
            check=True,
            capture_output=True,
            text=True,
        )
        return read_csv(out)

    return run


class Tuned:
    """One built-in case synthesised with `--fmu-out`: the synthesis directory, the FMU bundle
    (tuned PID, plant and faults FMUs, SSP, parameter set, phi_star.csv) and result.json."""

    def __init__(self, case, synthesis, fmu):
        self.case = case
        self.synthesis = synthesis
        self.fmu = fmu
        self.result_path = synthesis / "result.json"
        self.result = json.loads(self.result_path.read_text())
        self.plant = fmu / "faultpid_plant.fmu"
        self.pid = fmu / "faultpid_pid.fmu"
        self.faults = fmu / "faultpid_faults.fmu"
        self.ssv = fmu / "faultpid_loop.ssv"
        self.ssp = fmu / "faultpid_loop.ssp"
        self.phi_star = fmu / "phi_star.csv"


def synthesise_bundles(faultpid_bin, fmu_dir, tmp_path_factory, method):
    """Both built-in cases synthesised with `faultpid synthesize --method METHOD --fmu-out DIR
    --fmu-from <the untuned FMUs>`: {case: Tuned}."""
    cases = {}
    for case in ("paper", "engineering"):
        base = tmp_path_factory.mktemp(f"tuned-{method}-{case}")
        subprocess.run(
            [str(faultpid_bin), "synthesize", "--case", case, "--method", method, "--no-plots",
             "--out", str(base / "synthesis"), "--fmu-out", str(base / "fmu"), "--fmu-from", str(fmu_dir)],
            check=True, capture_output=True, text=True,
        )
        cases[case] = Tuned(case, base / "synthesis", base / "fmu")
    return cases


@pytest.fixture(scope="session")
def tuned(faultpid_bin, fmu_dir, tmp_path_factory):
    """Both built-in cases (paper, engineering) synthesised once per session for a feedthrough
    master, `--method sampled` (the sampled-data game is the loop the FMUs run; the paper case's
    SPEC discretisation is AB4, which no co-simulation reproduces). Returns
    {"cases": {case: Tuned}, "untuned_pid_bytes": the untuned PID FMU's bytes before}."""
    before = (fmu_dir / "faultpid_pid.fmu").read_bytes()
    cases = synthesise_bundles(faultpid_bin, fmu_dir, tmp_path_factory, "sampled")
    return {"cases": cases, "untuned_pid_bytes": before}


@pytest.fixture(scope="session")
def tuned_jacobi(faultpid_bin, fmu_dir, tmp_path_factory):
    """Both built-in cases synthesised once per session for a Jacobi master, `--method
    sampled-delay` (the one-sample-delay game). Returns {case: Tuned}."""
    return synthesise_bundles(faultpid_bin, fmu_dir, tmp_path_factory, "sampled-delay")
