"""The plant FMU alone, driven through fmpy by an input CSV (gravity compensation plus steps, with
sensor and actuator faults), against simulations of the same inputs by the core library
(`faultpid fmu reference`, which uses no FMU code)."""

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv

from fmu_helpers import max_abs_diff, names

G_COMP = 9.81 * 3.5  # g*(m2 + m3): holds joint 2 against gravity
STATES = names("q") + names("qdot")
READINGS = names("q_meas") + names("qdot_meas")
# Fa[3,3] = 1 makes the actuator fault phi_a[3] act; the reference gets the same through a config.
START = {"Fa[3,3]": 1.0, "Fp[1,2]": 0.5}
CONFIG = """
[channels]
Fa = [[0, 0, 0], [0, 0, 0], [0, 0, 1]]
Fp = [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]
"""


def write_inputs(path, ramps):
    """u = gravity compensation plus steps; faults: steps (and, if `ramps`, linear ramps).
    Every step sits on the 1 ms grid, as a repeated time (fmpy's input-event convention)."""
    rows = [
        # time,  u1,   u2,           u3,   phi_p1, phi_p2, phi_v2, phi_a3
        (0.0,    0.0,  G_COMP,       0.0,  0.0,    0.0,    0.0,    0.0),
        (0.3,    0.0,  G_COMP,       0.0,  0.0,    0.0,    0.0,    0.0),
        (0.3,    2.0,  G_COMP + 1.0, 0.0,  0.0,    0.0,    0.0,    0.0),
        (0.5,    2.0,  G_COMP + 1.0, 0.0,  0.0,    0.0,    0.0,    0.0),
        (0.5,    2.0,  G_COMP + 1.0, 1.5,  0.05,   0.0,    0.0,    0.0),
        (0.8,    2.0,  G_COMP + 1.0, 1.5,  0.05,   0.0,    0.0,    0.0),
        (0.8,   -1.0,  G_COMP - 0.5, 1.5,  0.05,   0.02,   0.0,    0.0),
        (1.0,   -1.0,  G_COMP - 0.5, 1.5,  0.05,   0.02,   0.0,    0.0),
        (1.0,   -1.0,  G_COMP - 0.5, -0.5, 0.05,   0.02,   0.1,    0.3),
        (2.0,   -1.0,  G_COMP - 0.5, -0.5, 0.05,   0.02,   0.1,    0.3),
    ]
    if ramps:
        rows[-1] = (2.0, -1.0, G_COMP - 0.5, -0.5, 0.05, 0.02, 0.4, -0.5)
    header = "time,u[1],u[2],u[3],phi_p[1],phi_p[2],phi_v[2],phi_a[3]"
    path.write_text(header + "\n" + "\n".join(",".join(repr(v) for v in r) for r in rows) + "\n")
    return path


@pytest.fixture
def config(tmp_path):
    path = tmp_path / "channels.toml"
    path.write_text(CONFIG)
    return path


def fmpy_run(plant_fmu, inputs, interface, step, start=None, **kwargs):
    return simulate_fmu(
        str(plant_fmu),
        fmi_type=interface,
        stop_time=2.0,
        output_interval=step,
        input=read_csv(inputs),
        start_values={**START, **(start or {})},
        output=STATES + READINGS,
        **kwargs,
    )


def test_cosimulation_matches_the_core_ab4_to_1e_10(plant_fmu, reference, config, tmp_path):
    inputs = write_inputs(tmp_path / "in.csv", ramps=True)
    for step in (1e-3, 2e-3):
        fmu = fmpy_run(plant_fmu, inputs, "CoSimulation", step)
        ref = reference("plant-ab4", "--input", inputs, "--config", config, "--step", step)
        assert len(fmu) == len(ref) == round(2.0 / step) + 1
        assert np.allclose(fmu["time"], ref["time"], rtol=0, atol=1e-12)
        err = max_abs_diff(fmu, ref, STATES + READINGS)
        print(f"CS plant vs core AB4 (H = {step}, h = 1e-3): max |diff| = {err:.3e}")
        assert err <= 1e-10
        # The inputs really moved the plant (not a trivial agreement).
        assert np.ptp(fmu["q[1]"]) > 0.1 and np.ptp(fmu["q[3]"]) > 0.01


def test_model_exchange_under_cvode_matches_the_adaptive_reference_to_1e_6(plant_fmu, reference, config, tmp_path):
    inputs = write_inputs(tmp_path / "in.csv", ramps=False)
    fmu = fmpy_run(plant_fmu, inputs, "ModelExchange", 1e-3, solver="CVode", relative_tolerance=1e-9)
    ref = reference("plant-exact", "--input", inputs, "--config", config, "--step", 1e-3)
    # fmpy records each input event twice (before and after it); the states are continuous, so
    # keep one row per time and compare at the regular points.
    events = len(fmu) - len(ref)
    fmu = fmu[np.unique(fmu["time"], return_index=True)[1]]
    assert events == 4 and len(fmu) == len(ref)
    assert np.allclose(fmu["time"], ref["time"], rtol=0, atol=1e-12)
    err = max_abs_diff(fmu, ref, STATES)
    print(f"ME plant (CVode, rtol 1e-9) vs core DOP853 reference: max |diff| = {err:.3e}")
    assert err <= 1e-6


@pytest.mark.parametrize("step", [2.5e-3, 0.3e-3, 1.7e-3])
def test_any_communication_step_works_and_stays_accurate(plant_fmu, reference, config, tmp_path, step):
    """Steps that are not multiples of h (h = 1 ms) end with an RK4 remainder step and restart the
    AB4 start-up: the result still converges to the exact solution of the held-input system.
    (Constant inputs, so that input timing cannot differ between fmpy and the reference.)"""
    inputs = tmp_path / "constant.csv"
    inputs.write_text(f"time,u[1],u[2],u[3],phi_a[3]\n0,2.0,{G_COMP + 1.0},1.5,0.3\n2,2.0,{G_COMP + 1.0},1.5,0.3\n")
    stop = round(2.0 / step) * step
    fmu = simulate_fmu(str(plant_fmu), fmi_type="CoSimulation", stop_time=stop, output_interval=step,
                       input=read_csv(inputs), start_values=START, output=STATES)
    ref = reference("plant-exact", "--input", inputs, "--config", config, "--step", step, "--stop", stop)
    n = min(len(fmu), len(ref))
    assert abs(n - len(ref)) <= 1
    err = max_abs_diff(fmu[:n], ref[:n], STATES)
    print(f"CS plant, H = {step} (not a multiple of h): max |diff| to the exact held-input solution = {err:.3e}")
    assert err <= 1e-7


def test_rk4_cosimulation_matches_the_core_rk4_to_1e_10(plant_fmu, reference, config, tmp_path):
    """`integrator = 2` (an Integer start value through fmpy, i.e. fmi2SetInteger): every internal
    step is one classical RK4 step with the inputs held — the core's `rk4::step` (`faultpid fmu
    reference --scheme plant-rk4`). H = h, H = 2h (two RK4 sub-steps of h) and H = 2.5h (two
    steps of h and the remainder)."""
    inputs = write_inputs(tmp_path / "in.csv", ramps=True)
    for step in (1e-3, 2e-3, 2.5e-3):
        fmu = fmpy_run(plant_fmu, inputs, "CoSimulation", step, start={"integrator": 2})
        ref = reference("plant-rk4", "--input", inputs, "--config", config, "--step", step)
        assert len(fmu) == len(ref) == round(2.0 / step) + 1
        assert np.allclose(fmu["time"], ref["time"], rtol=0, atol=1e-12)
        err = max_abs_diff(fmu, ref, STATES + READINGS)
        print(f"CS plant integrator=2 vs core RK4 (H = {step}, h = 1e-3): max |diff| = {err:.3e}")
        assert err <= 1e-10
        assert np.ptp(fmu["q[1]"]) > 0.1 and np.ptp(fmu["q[3]"]) > 0.01
        # Not the AB4 run under another name: on multiples of h the two integrators differ
        # measurably. At H = 2.5h AB4 restarts at every communication point and never leaves its
        # RK4 start-up (two RK4 steps of h and the RK4 remainder), so there both are the same.
        ab4 = fmpy_run(plant_fmu, inputs, "CoSimulation", step)
        gap = max_abs_diff(fmu, ab4, STATES)
        print(f"  integrator=2 vs integrator=1 (AB4) at H = {step}: max |diff| = {gap:.3e}")
        if step == 2.5e-3:
            assert gap == 0.0
        else:
            assert gap > 1e-6


def test_rk4_plant_with_the_pid_is_the_sampled_data_loop(plant_fmu, pid_fmu, reference, tmp_path):
    """Plant (integrator = 2) + PID co-simulated by a feedthrough master written here (sample the
    readings, u = PID(readings), step both by H with everything held) against the core's
    `--scheme cosim-rk4`."""
    from fmu_helpers import Instance

    faults = tmp_path / "faults.csv"
    faults.write_text("time,phi_p[1],phi_v[2]\n0,0,0\n0.5,0,0\n0.5,0.05,0\n1.0,0.05,0.2\n")
    signals = read_csv(faults)
    from fmpy.simulation import Input

    plant, pid = Instance(plant_fmu).instantiate(), Instance(pid_fmu).instantiate()
    try:
        plant.init(start={"integrator": 2}, stop=1.0)
        pid.init(stop=1.0)
        assert plant.get_int(["integrator"]) == [2]
        fault_input = Input(plant.fmu, plant.md, signals)
        rows, step = [], 1e-3
        readings_names = names("q_meas") + names("qdot_meas")
        for k in range(1001):
            t = k * step
            fault_input.apply(t, continuous=True, discrete=True, after_event=True)
            readings = plant.get(readings_names)
            pid.set(dict(zip(readings_names, readings)))
            u = pid.get(names("u"))
            plant.set(dict(zip(names("u"), u)))
            rows.append(plant.get(STATES) + u)
            if k < 1000:
                plant.fmu.doStep(t, step)
                pid.fmu.doStep(t, step)
    finally:
        plant.close()
        pid.close()
    fmu = np.array(rows)
    ref = reference("cosim-rk4", "--input", faults, "--step", 1e-3, "--stop", 1.0)
    expected = np.column_stack([ref[c] for c in STATES + names("u")])
    err = float(np.max(np.abs(fmu - expected)))
    print(f"plant(integrator=2)+PID feedthrough loop vs core cosim-rk4 (H = 1e-3): max |diff| = {err:.3e}")
    assert err <= 1e-9
    assert np.ptp(fmu[:, 0]) > 0.1
