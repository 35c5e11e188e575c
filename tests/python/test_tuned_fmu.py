"""The tuned PID FMU of `faultpid synthesize --fmu-out` / `faultpid fmu tune`: every importer sees
k* (XML start values, the binary's own defaults), the GUID is new, the untuned FMU is untouched, the
bundle's plant carries the case on the untuned binary,
and a failed synthesis (or a result without gains) leaves an existing FMU byte for byte as it was."""

import hashlib
import json
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from fmu_helpers import Instance, load_master, names

master = load_master()
GAINS = [f"{g}[{j}]" for g in ("KP", "KD", "KI") for j in (1, 2, 3)]


def kstar(result):
    g = result["gains"]
    return [*g["kp"], *g["kd"], *g["ki"]]


def sha(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize("case", ["paper", "engineering"])
def test_fmpy_reads_kstar_from_the_tuned_fmu_with_and_without_default_start_values(tuned, case):
    t = tuned["cases"][case]
    want = kstar(t.result)
    for apply in (False, True):
        r = simulate_fmu(str(t.pid), stop_time=0.002, output_interval=0.001, output=GAINS,
                         apply_default_start_values=apply)
        got = [float(r[n][0]) for n in GAINS]
        print(f"{case}: gains through fmpy (apply_default_start_values={apply}) = {got}")
        assert got == want  # exact: shortest round-trip decimal in XML and defaults
    # The XML start values are k* too, and the binary uses them: with zero readings u1(0) = KP1*q_ref1.
    md = read_model_description(str(t.pid))
    starts = {v.name: v.start for v in md.modelVariables}
    assert [float(starts[n]) for n in GAINS] == want
    r = simulate_fmu(str(t.pid), stop_time=0.001, output_interval=0.001, output=["u[1]"])
    assert r["u[1]"][0] == pytest.approx(want[0] * np.pi / 2, rel=1e-15)
    assert validate_fmu(str(t.pid)) == []


def test_tuned_guid_is_new_and_the_untuned_fmu_is_unchanged(tuned, pid_fmu):
    untuned_guid = read_model_description(str(pid_fmu)).guid
    guids = {case: read_model_description(str(t.pid)).guid for case, t in tuned["cases"].items()}
    print(f"GUIDs: untuned {untuned_guid}, tuned {guids}")
    assert untuned_guid not in guids.values()
    assert guids["paper"] != guids["engineering"]
    assert pid_fmu.read_bytes() == tuned["untuned_pid_bytes"]
    for case, t in tuned["cases"].items():
        # Only the start values changed: the binary is byte for byte the untuned one.
        with zipfile.ZipFile(pid_fmu) as a, zipfile.ZipFile(t.pid) as b:
            so = "binaries/linux64/faultpid_pid.so"
            assert a.read(so) == b.read(so)
            record = json.loads(b.read("resources/tuning.json"))
        assert record["status"] == t.result["status"] and record["guid"] == guids[case]
        assert record["untuned_guid"] == untuned_guid
        assert [*record["gains"]["kp"], *record["gains"]["kd"], *record["gains"]["ki"]] == kstar(t.result)
        # The plant in the bundle carries the case as its own defaults (a new GUID), on the
        # untuned plant's binary byte for byte; its start values are the case's parameters.
        untuned_plant = pid_fmu.parent / "faultpid_plant.fmu"
        with zipfile.ZipFile(untuned_plant) as a, zipfile.ZipFile(t.plant) as b:
            so = "binaries/linux64/faultpid_plant.so"
            assert a.read(so) == b.read(so)
        plant_md = read_model_description(str(t.plant))
        assert plant_md.guid != read_model_description(str(untuned_plant)).guid
        plant_case, pid_case = master.read_parameters(t.ssv)
        starts = {v.name: float(v.start) for v in plant_md.modelVariables if v.start is not None}
        assert {k: starts[k] for k in plant_case} == plant_case
        pid_starts = {v.name: float(v.start) for v in read_model_description(str(t.pid)).modelVariables
                      if v.start is not None}
        assert {k: pid_starts[k] for k in pid_case} == pid_case


def test_the_paper_case_fmu_says_the_bound_was_not_attained(tuned):
    t = tuned["cases"]["paper"]
    assert t.result["status"] == "bound_not_attained" and t.result["mu_min"] is None
    with zipfile.ZipFile(t.pid) as z:
        record = json.loads(z.read("resources/tuning.json"))
    assert record["bound_attained"] is False and record["mu_min"] is None
    assert tuned["cases"]["engineering"].result["status"] == "attained"


def test_fmu_tune_command_writes_the_same_fmu_and_keeps_the_source(tuned, pid_fmu, faultpid_bin, tmp_path):
    t = tuned["cases"]["engineering"]
    before = sha(pid_fmu)
    out = tmp_path / "tuned.fmu"
    subprocess.run([str(faultpid_bin), "fmu", "tune", "--gains", str(t.result_path), str(pid_fmu), "--out", str(out)],
                   check=True, capture_output=True, text=True)
    assert sha(pid_fmu) == before
    # Same inputs, same bytes (deterministic packaging; the record names the result file).
    assert out.read_bytes() == t.pid.read_bytes()
    # In place: the file is replaced by the tuned one; tuning a tuned FMU again is idempotent.
    copy = tmp_path / "faultpid_pid.fmu"
    shutil.copy(pid_fmu, copy)
    for _ in range(2):
        subprocess.run([str(faultpid_bin), "fmu", "tune", "--gains", str(t.result_path), str(copy)],
                       check=True, capture_output=True, text=True)
        assert read_model_description(str(copy)).guid == read_model_description(str(t.pid)).guid


def run_fails(cmd, needle):
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode != 0, done.stdout
    assert needle in done.stderr, done.stderr
    return done


def test_a_failed_synthesis_leaves_the_fmus_byte_for_byte_unchanged(faultpid_bin, fmu_dir, tuned, tmp_path):
    # An existing bundle (tuned before), then a synthesis that fails: nothing in it may change.
    bundle = tmp_path / "bundle"
    shutil.copytree(tuned["cases"]["engineering"].fmu, bundle)
    before = {p.name: p.read_bytes() for p in bundle.iterdir()}
    synth = tmp_path / "synth"
    run_fails([str(faultpid_bin), "synthesize", "--case", "paper", "--mu", "1e-3", "--no-plots", "--out", str(synth),
               "--fmu-out", str(bundle)], "no gains written")
    assert json.loads((synth / "failure.json").read_text())["status"] == "failed"
    assert not (synth / "result.json").exists()
    assert {p.name: p.read_bytes() for p in bundle.iterdir()} == before
    # Nor can a failure record (or a result without gains) be written into an FMU.
    target = bundle / "faultpid_pid.fmu"
    run_fails([str(faultpid_bin), "fmu", "tune", "--gains", str(synth / "failure.json"), str(target)],
              "has no gains")
    broken = tmp_path / "broken.json"
    result = json.loads((tuned["cases"]["engineering"].result_path).read_text())
    result["gains"]["kd"] = [1.0, -2.0, 3.0]
    broken.write_text(json.dumps(result))
    run_fails([str(faultpid_bin), "fmu", "tune", "--gains", str(broken), str(target)], "`gains.kd[1]`")
    del result["gains"]
    broken.write_text(json.dumps(result))
    run_fails([str(faultpid_bin), "fmu", "tune", "--gains", str(broken), str(target)], "`gains`: missing")
    # The plant FMU is not a PID FMU.
    run_fails([str(faultpid_bin), "fmu", "tune", "--gains", str(tuned["cases"]["engineering"].result_path),
               str(bundle / "faultpid_plant.fmu"), "--out", str(tmp_path / "x.fmu")], "not the faultpid PID FMU")
    assert not (tmp_path / "x.fmu").exists()
    assert {p.name: p.read_bytes() for p in bundle.iterdir()} == before


def test_an_fmu_from_another_build_is_refused(tuned, pid_fmu, faultpid_bin, tmp_path):
    # A PID FMU whose XML does not match what this build's describe renders from its defaults
    # (here: a model description edited by hand, GUID recomputed by nobody) is not tuned.
    with zipfile.ZipFile(pid_fmu) as src:
        items = [(i, src.read(i.filename)) for i in src.infolist()]
    odd = tmp_path / "odd.fmu"
    with zipfile.ZipFile(odd, "w", zipfile.ZIP_DEFLATED) as dst:
        for item, data in items:
            if item.filename == "modelDescription.xml":
                data = data.replace(b"Proportional gain", b"P gain")
            dst.writestr(item, data)
    run_fails([str(faultpid_bin), "fmu", "tune", "--gains", str(tuned["cases"]["paper"].result_path), str(odd),
               "--out", str(tmp_path / "y.fmu")], "packaged by another build")
    assert not (tmp_path / "y.fmu").exists()


def test_the_tuned_pid_drives_the_plant_with_kstar_in_an_fmpy_instance(tuned):
    """The bundle's plant and tuned PID, instantiated through fmpy's low-level API and coupled by
    hand (feedthrough, H = τ, 200 steps): with no PID parameter set, the PID's parameters are k*, its
    command at every step is the documented law u = −KP(q̄ − q_ref) − KD·q̄̇ − KI·υ + g(q̄) evaluated
    here with numpy from the readings it was given, its integral advances by υ += H·(q̄ − q_ref), and
    the plant, driven by it, moves toward q_ref. (No parameter is applied to either FMU: both carry
    the case as their own defaults.)"""
    t = tuned["cases"]["engineering"]
    cfg, g = t.result["config"], t.result["gains"]
    tau = t.result["integrator"]["tau"]
    kp, kd, ki = (np.array(g[k]) for k in ("kp", "kd", "ki"))
    q_ref = np.array(cfg["controller"]["q_ref"])
    r = cfg["robot"]["cylindrical"]
    grav = np.array([0.0, r["g"] * (r["m2"] + r["m3"]), 0.0])  # g(q) of this robot is constant
    plant = Instance(t.plant, name="plant").instantiate().init(stop=1.0)
    pid = Instance(t.pid, name="pid").instantiate().init(stop=1.0)
    readings = names("q_meas") + names("qdot_meas")
    try:
        assert pid.get(GAINS) == kstar(t.result)
        q0 = np.array(plant.get(names("q")))
        worst_u, worst_ups = 0.0, 0.0
        for i in range(200):
            y = plant.get(readings)
            pid.set(dict(zip(readings, y)))
            q_meas, qdot_meas = np.array(y[:3]), np.array(y[3:])
            ups = np.array(pid.get(names("ups")))
            u = np.array(pid.get(names("u")))
            law = -kp * (q_meas - q_ref) - kd * qdot_meas - ki * ups + grav
            worst_u = max(worst_u, float(np.max(np.abs(u - law) / (1.0 + np.abs(law)))))
            plant.set(dict(zip(names("u"), u)))
            plant.fmu.doStep(i * tau, tau)  # fmpy raises on a status above fmi2Warning
            pid.fmu.doStep(i * tau, tau)
            ups_next = np.array(pid.get(names("ups")))
            worst_ups = max(worst_ups, float(np.max(np.abs(ups_next - (ups + tau * (q_meas - q_ref))))))
        q = np.array(plant.get(names("q")))
        print(f"200 steps: max |u − law|/(1 + |law|) {worst_u:.1e}, max |υ⁺ − (υ + H·r)| {worst_ups:.1e}; "
              f"|q − q_ref| {np.abs(q0 - q_ref)} → {np.abs(q - q_ref)}")
        assert worst_u <= 1e-14 and worst_ups <= 1e-15
        assert np.all(np.abs(q - q_ref) < np.abs(q0 - q_ref))
    finally:
        plant.close()
        pid.close()
