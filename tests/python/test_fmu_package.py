"""The packaged FMUs as files: fmpy validation, archive layout, exported symbols, shared-library
dependencies, the shipped defaults, and `fmpy simulate` in both interfaces."""

import csv
import pathlib
import re
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMPY = [sys.executable, "-m", "fmpy"]
MODELS = ["faultpid_plant", "faultpid_pid", "faultpid_faults"]

# The 44 functions of FMI 2.0 (fmi2Functions.h): common, model exchange, co-simulation.
FMI2_FUNCTIONS = sorted("""
fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset
fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean
fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize
fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative fmi2EnterEventMode
fmi2NewDiscreteStates fmi2EnterContinuousTimeMode fmi2CompletedIntegratorStep fmi2SetTime
fmi2SetContinuousStates fmi2GetDerivatives fmi2GetEventIndicators fmi2GetContinuousStates
fmi2GetNominalsOfContinuousStates fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives
fmi2DoStep fmi2CancelStep fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus
fmi2GetBooleanStatus fmi2GetStringStatus""".split())


@pytest.fixture(params=MODELS)
def model(request, fmu_dir):
    return request.param, fmu_dir / f"{request.param}.fmu"


def test_fmpy_validation_finds_no_problems(model):
    _, path = model
    assert validate_fmu(str(path)) == []
    result = subprocess.run(FMPY + ["validate", str(path)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "No problems found" in result.stdout


def test_archive_layout_and_committed_xml(model):
    name, path = model
    with zipfile.ZipFile(path) as z:
        entries = sorted(z.namelist())
        assert entries == sorted([
            "modelDescription.xml",
            f"binaries/linux64/{name}.so",
            "documentation/index.html",
            "resources/defaults.txt",
            "resources/robot.json",
        ])
        assert not any("\\" in e or e.startswith((".", "/")) for e in entries)
        xml = z.read("modelDescription.xml").decode()
        html = z.read("documentation/index.html").decode()
        defaults = z.read("resources/defaults.txt").decode()
    # The packaged XML is the committed one (no overrides at packaging).
    assert xml == (ROOT / "modelDescription" / f"{name}.xml").read_text()
    md = read_model_description(str(path))
    assert md.coSimulation.modelIdentifier == md.modelExchange.modelIdentifier == name
    assert md.guid in html
    # Every variable is documented, and the defaults file equals the XML start values.
    shipped = {}
    for line in defaults.splitlines():
        if line.strip() and not line.startswith("#"):
            key, value = (s.strip() for s in line.split("=", 1))
            shipped[key] = float(value)
    starts = {v.name: float(v.start) for v in md.modelVariables if v.start is not None}
    assert shipped == starts
    for v in md.modelVariables:
        assert f"<code>{v.name}</code>" in html
        assert (v.unit is None) == (v.type == "Integer"), v.name


def test_units_are_defined_with_base_units(model):
    _, path = model
    md = read_model_description(str(path))
    defined = {u.name: u for u in md.unitDefinitions}
    for v in md.modelVariables:
        if v.type != "Integer":
            assert v.unit in defined, v.name
    assert defined["N.m"].baseUnit.kg == 1 and defined["N.m"].baseUnit.m == 2 and defined["N.m"].baseUnit.s == -2
    assert md.defaultExperiment.startTime == "0" and md.defaultExperiment.stopTime == "2"
    assert float(md.defaultExperiment.stepSize) == 1e-3


def test_44_fmi2_symbols_and_only_system_libraries(model, tmp_path):
    name, path = model
    with zipfile.ZipFile(path) as z:
        z.extract(f"binaries/linux64/{name}.so", tmp_path)
    so = tmp_path / "binaries" / "linux64" / f"{name}.so"
    nm = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True)
    exported = sorted(line.split()[-1] for line in nm.stdout.splitlines() if " T " in line)
    fmi2 = [s for s in exported if s.startswith("fmi2")]
    print(f"{name}: {len(fmi2)} fmi2* symbols, {len(exported)} exported functions in total")
    assert fmi2 == FMI2_FUNCTIONS
    assert len(fmi2) == 44
    assert exported == fmi2, "no other functions are exported"
    ldd = subprocess.run(["ldd", str(so)], capture_output=True, text=True, check=True).stdout
    libs = sorted(re.findall(r"^\s*(\S+)", ldd, re.M))
    allowed = re.compile(r"^(linux-vdso\.so\.1|libc\.so\.6|libm\.so\.6|libgcc_s\.so\.1|/lib64/ld-linux-x86-64\.so\.2)$")
    print(f"{name}: ldd {libs}")
    assert all(allowed.match(lib) for lib in libs), libs
    # The highest glibc symbol version it needs (fmpy's wheels need glibc >= 2.34 anyway).
    objdump = subprocess.run(["objdump", "-T", str(so)], capture_output=True, text=True, check=True).stdout
    versions = sorted({tuple(map(int, v.split("."))) for v in re.findall(r"GLIBC_(\d+\.\d+(?:\.\d+)?)", objdump)})
    print(f"{name}: highest GLIBC symbol version {'.'.join(map(str, versions[-1]))}")
    assert versions[-1] <= (2, 34)


@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
def test_fmpy_simulate_runs_each_fmu_in_both_interfaces(model, interface, tmp_path):
    name, path = model
    out = tmp_path / "result.csv"
    args = FMPY + ["simulate", str(path), "--interface-type", interface, "--output-file", str(out)]
    if interface == "ModelExchange":
        args += ["--solver", "CVode", "--relative-tolerance", "1e-9"]
    subprocess.run(args, check=True, capture_output=True, text=True)
    with out.open() as f:
        rows = list(csv.DictReader(f))
    last = {k.strip('"'): float(v) for k, v in rows[-1].items()}
    assert last["time"] == pytest.approx(2.0)
    if name == "faultpid_plant":
        # No force, no faults: joint 2 falls freely, q2 = -g t^2/2, the others stay at rest.
        assert last["q[2]"] == pytest.approx(-9.81 * 2.0**2 / 2, rel=1e-9)
        assert last["qdot[2]"] == pytest.approx(-9.81 * 2.0, rel=1e-9)
        assert last["q[1]"] == 0.0 and last["q[3]"] == 0.0
    elif name == "faultpid_faults":
        # No table and no scenario: every fault signal is zero.
        phi = [k for k in last if k.startswith("phi_")]
        assert len(phi) == 9 and all(last[k] == 0.0 for k in phi)
    else:
        # Readings stuck at 0: u1 = KP1*q_ref1 + KI1*q_ref1*t (ups1 = -q_ref1*t).
        q_ref = np.pi / 2
        assert last["u[1]"] == pytest.approx(120 * q_ref + 50 * q_ref * 2.0, rel=1e-9)
        assert last["u[2]"] == pytest.approx(100 * 0.2 + 50 * 0.2 * 2.0 + 9.81 * 3.5, rel=1e-9)
