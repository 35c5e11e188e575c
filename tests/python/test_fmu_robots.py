"""Every FMU property for every robot: the plant and PID FMUs packaged by `faultpid fmu build`
for each robot of ROBOTS (the paper's cylindrical robot by default, a configured robot with
`--config`), with the variables sized to the robot's n read from the model description. Checks:
fmpy validation, exact directional derivatives against central differences, the plant in
co-simulation against the core's AB4 (`faultpid fmu reference`) and in model exchange (CVode)
against the adaptive reference, and the tuned gains' round trip (`faultpid fmu tune`)."""

import json
import os
import pathlib
import subprocess
import zipfile

import numpy as np
import pytest
from ctypes import POINTER, c_double
from fmpy import read_model_description, simulate_fmu
from fmpy.util import read_csv
from fmpy.validation import validate_fmu

from fmu_helpers import Instance, max_abs_diff

ROOT = pathlib.Path(__file__).resolve().parents[2]

# name -> config file (None: the default build, the paper's robot). The 6-DOF UR5-class example
# arrives with the URDF robots on main (examples/ur5like.toml); it is tested as soon as it exists.
ROBOTS = {"paper": None}
UR5LIKE = pathlib.Path(os.environ.get("FAULTPID_UR5LIKE_CONFIG", ROOT / "examples" / "ur5like.toml"))
if UR5LIKE.is_file():
    ROBOTS["ur5like"] = UR5LIKE


@pytest.fixture(scope="session", params=sorted(ROBOTS))
def robot(request, fmu_dir, faultpid_bin, tmp_path_factory):
    """(name, config or None, directory with both FMUs, n)."""
    name = request.param
    config = ROBOTS[name]
    prebuilt = os.environ.get(f"FAULTPID_FMU_DIR_{name.upper()}")
    if config is None:
        out = fmu_dir
    elif prebuilt:
        out = pathlib.Path(prebuilt)  # scripts/test.sh builds it once
    else:
        out = tmp_path_factory.mktemp(f"fmu-{name}")
        subprocess.run([str(faultpid_bin), "fmu", "build", "--config", str(config), "--out", str(out)],
                       check=True, capture_output=True, text=True)
    md = read_model_description(str(out / "faultpid_plant.fmu"))
    n = sum(1 for v in md.modelVariables if v.name.startswith("q[") and v.causality == "output")
    return name, config, out, n


def names(prefix, n):
    return [f"{prefix}[{j}]" for j in range(1, n + 1)]


def config_args(config):
    return ["--config", str(config)] if config else []


def test_both_fmus_validate_and_are_sized_to_the_robot(robot):
    name, _, out, n = robot
    for model in ("faultpid_plant", "faultpid_pid"):
        path = out / f"{model}.fmu"
        problems = validate_fmu(str(path))
        print(f"{name}: {model} fmpy.validate problems: {len(problems)}")
        assert problems == []
        md = read_model_description(str(path))
        with zipfile.ZipFile(path) as z:
            robot_json = json.loads(z.read("resources/robot.json"))
        vars_ = {v.name: v for v in md.modelVariables}
        states = [v for v in md.modelVariables if v.derivative is not None]
        assert len(states) == (2 * n if model == "faultpid_plant" else n)
        for j in range(1, n + 1):
            v = vars_[f"u[{j}]"]
            # Units by joint kind, descriptions naming the joint.
            assert v.unit in ("N.m", "N"), v.unit
            assert f"joint {j} '" in v.description, v.description
        assert robot_json["model"] in ("cylindrical", "urdf")


def set_states(inst, x):
    x = np.ascontiguousarray(x, dtype=float)
    inst.fmu.setContinuousStates(x.ctypes.data_as(POINTER(c_double)), len(x))


def directional_worst(inst, unknowns, knowns, perturb):
    worst = 0.0
    for k in knowns:
        exact = np.array(inst.fmu.getDirectionalDerivative(inst.refs(unknowns), inst.refs([k]), [1.0]))
        x0 = inst.get([k])[0]
        eps = 1e-6 * max(abs(x0), 1.0)
        perturb(k, x0 + eps)
        plus = np.array(inst.get(unknowns))
        perturb(k, x0 - eps)
        minus = np.array(inst.get(unknowns))
        perturb(k, x0)
        fd = (plus - minus) / (2 * eps)
        rel = np.abs(exact - fd) / np.maximum(np.abs(fd), 1.0)
        worst = max(worst, float(rel.max()))
        assert np.all(rel <= 1e-6), (k, exact, fd)
    return worst


@pytest.mark.parametrize("model", ["faultpid_plant", "faultpid_pid"])
def test_directional_derivatives_match_central_differences(robot, model):
    name, _, out, n = robot
    inst = Instance(out / f"{model}.fmu", "ModelExchange").instantiate()
    try:
        rng = np.random.default_rng(5)
        if model == "faultpid_plant":
            off = {f"Fa[{i},{j}]": 0.3 * ((i + j) % 3) for i in range(1, n + 1) for j in range(1, n + 1)}
            inst.init(start={**off, "Fp[1,2]" if n > 1 else "Fp[1,1]": 0.4})
            states = names("q", n) + names("qdot", n)
            unknowns = [f"der({s})" for s in states]
            unknowns += names("q_meas", n) + names("qdot_meas", n)
            knowns = states + names("u", n) + names("phi_p", n) + names("phi_v", n) + names("phi_a", n)
        else:
            inst.init()
            states = names("ups", n)
            unknowns = names("u", n) + [f"der({s})" for s in states]
            knowns = states + names("q_meas", n) + names("qdot_meas", n)
        inst.fmu.enterContinuousTimeMode()
        set_states(inst, rng.uniform(-0.6, 0.6, len(states)))
        inputs = [k for k in knowns if k not in states]
        inst.set(dict(zip(inputs, rng.uniform(-0.5, 0.5, len(inputs)))))

        def perturb(k, value):
            if k in states:
                xs = np.array(inst.get(states))
                xs[states.index(k)] = value
                set_states(inst, xs)
            else:
                inst.set({k: value})

        worst = directional_worst(inst, unknowns, knowns, perturb)
        print(f"{name}: {model} ME directional derivatives ({len(unknowns)} unknowns x {len(knowns)} knowns) "
              f"vs central differences: worst relative deviation {worst:.2e}")
    finally:
        inst.close()


def write_inputs(path, n):
    """Steps on every joint's force and on some fault signals, on the 1 ms grid (repeated time =
    fmpy's input-event convention)."""
    cols = names("u", n) + ["phi_p[1]", f"phi_v[{n}]", f"phi_a[{n}]"]
    a = [0.5 * (-1) ** j for j in range(n)]
    b = [-0.3 + 0.1 * j for j in range(n)]
    rows = [(0.0, *a, 0, 0, 0), (0.2, *a, 0, 0, 0), (0.2, *b, 0.01, 0, 0), (0.35, *b, 0.01, 0, 0),
            (0.35, *b, 0.01, 0.05, 0.2), (0.5, *b, 0.01, 0.05, 0.2)]
    path.write_text("time," + ",".join(cols) + "\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows) + "\n")
    return path


def reference(faultpid_bin, scheme, config, inputs, step, stop, out):
    subprocess.run([str(faultpid_bin), "fmu", "reference", "--scheme", scheme, *config_args(config),
                    "--input", str(inputs), "--step", str(step), "--stop", str(stop), "--out", str(out)],
                   check=True, capture_output=True, text=True)
    return read_csv(out)


def test_plant_cosimulation_and_model_exchange_match_the_core(robot, faultpid_bin, tmp_path):
    name, config, out, n = robot
    stop = 0.5
    inputs = write_inputs(tmp_path / "in.csv", n)
    states = names("q", n) + names("qdot", n)
    plant = str(out / "faultpid_plant.fmu")
    # AB4 explicitly: a case tuned for the sampled game (the UR5-class example) defaults the
    # plant to integrator = 2 (RK4 with held inputs), which `plant-rk4` checks elsewhere.
    cs = simulate_fmu(plant, fmi_type="CoSimulation", stop_time=stop, output_interval=1e-3,
                      input=read_csv(inputs), output=states + names("q_meas", n),
                      start_values={"integrator": 1})
    ref = reference(faultpid_bin, "plant-ab4", config, inputs, 1e-3, stop, tmp_path / "ab4.csv")
    assert len(cs) == len(ref) == 501
    err = max_abs_diff(cs, ref, states)
    print(f"{name}: plant CS (AB4, H = h = 1 ms) vs faultpid fmu reference plant-ab4: max |diff| = {err:.3e}")
    assert err <= 1e-10
    assert max(np.ptp(cs[s]) for s in states) > 1e-3  # the plant moved
    # rtol 1e-11: the light wrist links of a UR5-class arm reach hundreds of rad/s under these
    # torques, where CVode's 1e-9 leaves 1.3e-5 absolute (1.7e-8 relative).
    me = simulate_fmu(plant, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-11, stop_time=stop,
                      output_interval=1e-3, input=read_csv(inputs), output=states)
    me = me[np.unique(me["time"], return_index=True)[1]]
    exact = reference(faultpid_bin, "plant-exact", config, inputs, 1e-3, stop, tmp_path / "exact.csv")
    assert len(me) == len(exact)
    err = max_abs_diff(me, exact, states)
    scale = max(float(np.max(np.abs(exact[s]))) for s in states)
    print(f"{name}: plant ME (CVode, rtol 1e-11) vs the adaptive reference: max |diff| = {err:.3e} "
          f"(largest |state| {scale:.3g})")
    assert err <= 1e-6


def test_tuned_gains_round_trip(robot, faultpid_bin, tmp_path):
    """`faultpid fmu tune` writes n gains per group into the PID FMU of this robot; the binary
    then uses them (u at zero readings = KP*q_ref + g(0)), the robot and its GUID input stay."""
    name, config, out, n = robot
    pid = out / "faultpid_pid.fmu"
    md = read_model_description(str(pid))
    starts = {v.name: float(v.start) for v in md.modelVariables if v.start is not None}
    gains = {g: [round(10.0 + 7.25 * j + 3.5 * i, 4) for j in range(n)] for i, g in enumerate(("kp", "kd", "ki"))}
    args = ["--check", str(config)] if config else ["--print-default"]
    cfg = subprocess.run([str(faultpid_bin), "config", *args], check=True, capture_output=True, text=True).stdout
    import tomllib
    result = {"status": "game_at_mu", "mu": 1.0, "message": "test gains", "case": name, "gains": gains,
              "config": tomllib.loads(cfg)}
    (tmp_path / "result.json").write_text(json.dumps(result))
    tuned = tmp_path / "tuned.fmu"
    subprocess.run([str(faultpid_bin), "fmu", "tune", "--gains", str(tmp_path / "result.json"), str(pid),
                    "--out", str(tuned)], check=True, capture_output=True, text=True)
    assert validate_fmu(str(tuned)) == []
    tmd = read_model_description(str(tuned))
    assert tmd.guid != md.guid
    tstarts = {v.name: float(v.start) for v in tmd.modelVariables if v.start is not None}
    for i, g in enumerate(("KP", "KD", "KI")):
        assert [tstarts[f"{g}[{j}]"] for j in range(1, n + 1)] == gains[g.lower()]
    with zipfile.ZipFile(pid) as a, zipfile.ZipFile(tuned) as b:
        assert a.read("resources/robot.json") == b.read("resources/robot.json")
        so = "binaries/linux64/faultpid_pid.so"
        assert a.read(so) == b.read(so)
    u = names("u", n)
    before = simulate_fmu(str(pid), stop_time=0.01, output_interval=0.01, output=u)
    after = simulate_fmu(str(tuned), stop_time=0.01, output_interval=0.01, output=u)
    worst = 0.0
    for j in range(1, n + 1):
        # u_j(0) - KP_j*q_ref_j is the gravity term, the same in both FMUs.
        g_before = before[f"u[{j}]"][0] - starts[f"KP[{j}]"] * starts[f"q_ref[{j}]"]
        g_after = after[f"u[{j}]"][0] - gains["kp"][j - 1] * starts[f"q_ref[{j}]"]
        worst = max(worst, abs(g_after - g_before))
    print(f"{name}: tuned PID FMU uses the new gains; gravity term unchanged to {worst:.1e}")
    assert worst <= 1e-12 * max(1.0, max(abs(x) for x in before[u[0]]))
