"""One source of defaults: the binary reads resources/defaults.txt, the XML carries the same
start values, and the GUID (a hash of the XML) is checked by the binary. Re-packaging with new
defaults needs no recompilation (the path issue 5's tuner takes); editing only one of the two
files is caught at fmi2Instantiate."""

import pathlib
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from fmu_helpers import Instance


def repack(source, target, replace):
    """Copy the FMU `source` to `target`, replacing the entries in `replace` (name -> bytes)."""
    with zipfile.ZipFile(source) as src, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            dst.writestr(item, replace.get(item.filename, src.read(item.filename)))
    return target


def instantiate_fails_with(path, needle):
    inst = Instance(path)
    try:
        with pytest.raises(Exception, match="Failed to instantiate"):
            inst.instantiate()
        assert needle in inst.last_message()[2], inst.messages
    finally:
        inst.close()


def test_editing_only_the_xml_or_only_the_defaults_is_refused(pid_fmu, tmp_path):
    with zipfile.ZipFile(pid_fmu) as z:
        xml = z.read("modelDescription.xml").decode()
        defaults = z.read("resources/defaults.txt").decode()
    assert 'name="KP[1]"' in xml and "KP[1] = 120\n" in defaults
    # XML start value changed, GUID left as is: the binary (KP[1] = 120) finds the XML next to
    # resources/ differs from the one it generates.
    lines = xml.split("\n")
    at = next(i for i, line in enumerate(lines) if 'name="KP[1]"' in line)
    lines[at + 1] = lines[at + 1].replace('start="120"', 'start="150"')
    edited_xml = repack(pid_fmu, tmp_path / "xml_only.fmu", {"modelDescription.xml": "\n".join(lines).encode()})
    instantiate_fails_with(edited_xml, "differs from the model description this binary generates")
    # Defaults file changed alone.
    edited_defaults = repack(pid_fmu, tmp_path / "defaults_only.fmu",
                             {"resources/defaults.txt": defaults.replace("KP[1] = 120", "KP[1] = 150").encode()})
    instantiate_fails_with(edited_defaults, "GUID mismatch")
    # A malformed defaults file is reported with its line.
    broken = repack(pid_fmu, tmp_path / "broken.fmu",
                    {"resources/defaults.txt": (defaults + "KP[1] = oops\n").encode()})
    instantiate_fails_with(broken, "line")


def test_repackaging_with_new_defaults_needs_no_recompilation(pid_fmu, faultpid_bin, tmp_path):
    describe = pathlib.Path(faultpid_bin).parent / "faultpid_pid-describe"
    assert describe.is_file(), describe
    with zipfile.ZipFile(pid_fmu) as z:
        (tmp_path / "old.txt").write_bytes(z.read("resources/defaults.txt"))
    gains = tmp_path / "gains.txt"
    gains.write_text("KP[1] = 126.6367\nKD[1] = 50.3292\nKI[1] = 45.9922\n")
    staging = tmp_path / "staging"
    out = subprocess.run([str(describe), "--out", str(staging), "--defaults", str(tmp_path / "old.txt"),
                          "--defaults", str(gains)], check=True, capture_output=True, text=True).stdout
    new_guid = out.split()[1]
    files = {str(p.relative_to(staging)): p.read_bytes() for p in staging.rglob("*") if p.is_file()}
    tuned = repack(pid_fmu, tmp_path / "tuned.fmu", files)  # the .so is copied byte for byte
    md = read_model_description(str(tuned))
    assert md.guid == new_guid != read_model_description(str(pid_fmu)).guid
    assert validate_fmu(str(tuned)) == []
    starts = {v.name: v.start for v in md.modelVariables}
    assert starts["KP[1]"] == "126.6367" and starts["KD[2]"] == "50"
    # Without any start values, the binary itself now uses the tuned gains: with zero readings,
    # u1(0) = KP1*q_ref1.
    result = simulate_fmu(str(tuned), stop_time=0.01, output_interval=0.01, output=["u[1]"])
    assert result["u[1]"][0] == pytest.approx(126.6367 * np.pi / 2, rel=1e-15)
    original = simulate_fmu(str(pid_fmu), stop_time=0.01, output_interval=0.01, output=["u[1]"])
    assert original["u[1]"][0] == pytest.approx(120 * np.pi / 2, rel=1e-15)
