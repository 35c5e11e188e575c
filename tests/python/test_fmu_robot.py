"""The robot description inside each FMU (`resources/robot.json`), read at fmi2Instantiate: a
missing or corrupt file makes fmi2Instantiate return NULL with a logged message (no crash), in
both interfaces; `faultpid fmu build --config` packages the configured robot and case."""

import json
import subprocess
import zipfile

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from fmu_helpers import Instance

MODELS = ["faultpid_plant", "faultpid_pid"]


def repack(source, target, replace=None, drop=()):
    """Copy the FMU `source` to `target`, replacing the entries in `replace` (name -> bytes) and
    leaving out those in `drop`."""
    replace = replace or {}
    with zipfile.ZipFile(source) as src, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            if item.filename not in drop:
                dst.writestr(item, replace.get(item.filename, src.read(item.filename)))
    return target


def instantiate_fails_with(path, kind, needle):
    inst = Instance(path, kind)
    try:
        with pytest.raises(Exception, match="Failed to instantiate"):
            inst.instantiate()
        status, _, message = inst.last_message()
        assert needle in message, inst.messages
        print(f"{path.name} ({kind}): {message}")
    finally:
        inst.close()


@pytest.mark.parametrize("kind", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("model", MODELS)
def test_missing_or_corrupt_robot_description_fails_instantiation(model, kind, fmu_dir, tmp_path):
    fmu = fmu_dir / f"{model}.fmu"
    with zipfile.ZipFile(fmu) as z:
        robot = json.loads(z.read("resources/robot.json"))
    assert robot["model"] == "cylindrical"
    cases = [
        ("missing", {}, ["resources/robot.json"], "resources/robot.json is missing"),
        ("truncated", {"resources/robot.json": b'{"model": "cylindrical", "L2": '}, [],
         "resources/robot.json is not a valid description"),
        ("binary", {"resources/robot.json": bytes(range(256))}, [], "cannot read"),
        ("unknown model", {"resources/robot.json": b'{"model": "hexapod"}'}, [], "unknown variant `hexapod`"),
        ("invalid constant", {"resources/robot.json": json.dumps({**robot, "m3": -1.0}).encode()}, [],
         "cylindrical.m3"),
        # A valid description of another robot than the XML and GUID were made for.
        ("other robot", {"resources/robot.json": json.dumps({**robot, "I1": 0.2}).encode()}, [], "GUID mismatch"),
    ]
    for tag, replace, drop, needle in cases:
        broken = repack(fmu, tmp_path / f"{model}-{tag.replace(' ', '_')}.fmu", replace, drop)
        instantiate_fails_with(broken, kind, needle)
    # The untouched FMU instantiates (the check above is not vacuous).
    inst = Instance(fmu, kind).instantiate()
    inst.close()


def test_fmu_build_with_config_packages_the_configured_robot_and_case(faultpid_bin, fmu_dir, tmp_path):
    config = tmp_path / "heavier.toml"
    config.write_text("[robot.cylindrical]\nm3 = 1.5\n\n[controller]\nkp = [130.0, 90.0, 40.0]\n"
                      "\n[initial]\nq0 = [0.1, 0.0, 0.05]\n")
    out = tmp_path / "fmu"
    subprocess.run([str(faultpid_bin), "fmu", "build", "--config", str(config), "--out", str(out)],
                   check=True, capture_output=True, text=True)
    for model in MODELS:
        path = out / f"{model}.fmu"
        assert validate_fmu(str(path)) == [], model
        with zipfile.ZipFile(path) as z:
            robot = json.loads(z.read("resources/robot.json"))
        assert robot["m3"] == 1.5 and robot["m2"] == 2.5, robot
        md = read_model_description(str(path))
        default = read_model_description(str(fmu_dir / f"{model}.fmu"))
        assert md.guid != default.guid
        starts = {v.name: v.start for v in md.modelVariables}
        assert starts["m3"] == "1.5"
        if model == "faultpid_pid":
            assert starts["KP[1]"] == "130" and starts["KD[1]"] == "110"
        else:
            assert starts["q0[1]"] == "0.1" and starts["q0[3]"] == "0.05"
    # The binary itself uses the configured case: with zero readings u1(0) = KP1*q_ref1 and the
    # compensated gravity is g*(m2 + m3) = 9.81*4.
    r = simulate_fmu(str(out / "faultpid_pid.fmu"), stop_time=0.01, output_interval=0.01, output=["u[1]", "u[2]"])
    assert r["u[1]"][0] == pytest.approx(130 * 1.5707963267948966, rel=1e-15)
    assert r["u[2]"][0] == pytest.approx(90 * 0.2 + 9.81 * 4.0, rel=1e-14)
    p = simulate_fmu(str(out / "faultpid_plant.fmu"), stop_time=0.01, output_interval=0.01, output=["q[1]"])
    assert p["q[1]"][0] == 0.1
