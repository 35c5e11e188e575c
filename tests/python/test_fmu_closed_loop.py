"""Plant FMU + PID FMU co-simulated through fmpy (scripts/fmu_cosim.py) with sensor faults from a
CSV, against (a) the core library's simulation of the same coupling scheme and (b) the
monolithic closed loop the synthesis uses (`faultpid simulate`, AB4 on x = [q_hat; q'; ups])."""

import importlib.util
import pathlib
import subprocess
import sys

import numpy as np
from fmpy.util import read_csv

from fmu_helpers import max_abs_diff, names

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("fmu_cosim", ROOT / "scripts" / "fmu_cosim.py")
fmu_cosim = importlib.util.module_from_spec(spec)
spec.loader.exec_module(fmu_cosim)

STATES = names("q") + names("qdot")
FAULTS = (
    "time,phi_p[1],phi_v[2],phi_p[3]\n"
    "0,0,0,0\n"
    "0.5,0,0,0\n"
    "0.5,0.05,0,0\n"
    "1.0,0.05,0,-0.01\n"
    "1.0,0.05,0.2,-0.01\n"
    "2.0,0.05,0.5,-0.01\n"
)


def test_fmpy_cosimulation_matches_the_same_coupling_in_rust_to_1e_9(plant_fmu, pid_fmu, reference, tmp_path):
    faults = tmp_path / "faults.csv"
    faults.write_text(FAULTS)
    fmu = fmu_cosim.cosimulate(plant_fmu, pid_fmu, step=1e-3, stop=2.0, faults=faults)
    ref = reference("cosim", "--input", faults, "--step", 1e-3)
    assert len(fmu) == len(ref) == 2001
    columns = STATES + names("q_meas") + names("qdot_meas") + names("u") + names("ups")
    err = max_abs_diff(fmu, ref, columns)
    print(f"fmpy plant+PID co-simulation vs Rust coupling scheme (H = 1e-3): max |diff| = {err:.3e}")
    assert err <= 1e-9
    # The faults reached the controller: the reading of joint 1 is offset by 0.05 after 0.5 s.
    late = fmu["time"] > 0.5
    assert np.allclose(fmu["q_meas[1]"][late] - fmu["q[1]"][late], 0.05, rtol=0, atol=1e-15)


def test_cosimulation_converges_to_the_monolithic_closed_loop(plant_fmu, pid_fmu, faultpid_bin, tmp_path):
    """The co-simulation holds u over a step and integrates ups exactly under held readings; the
    monolithic AB4 evaluates the controller inside the integrator. They differ by O(H)."""
    faults = tmp_path / "faults.csv"
    faults.write_text(FAULTS)
    errors = {}
    for step, n in ((1e-3, 2000), (5e-4, 4000)):
        fmu = fmu_cosim.cosimulate(plant_fmu, pid_fmu, step=step, stop=2.0, faults=faults,
                                   plant_start={"h": step})
        out = tmp_path / f"mono-{n}"
        subprocess.run([str(faultpid_bin), "simulate", "--no-plots", "--fault-csv", str(faults),
                        "--steps", str(n), "--out", str(out)], check=True, capture_output=True)
        mono = read_csv(out / "trajectory.csv")
        assert len(mono) == len(fmu) == n + 1
        assert np.allclose(mono["time"], fmu["time"], rtol=0, atol=1e-12)
        errors[step] = (max_abs_diff(fmu, mono, names("q")), max_abs_diff(fmu, mono, names("qdot")))
        print(f"co-simulation vs monolithic AB4 at H = tau = {step}: max |diff| "
              f"q {errors[step][0]:.3e}, qdot {errors[step][1]:.3e}")
    # Stated tolerances at the default step (the largest difference is in the first milliseconds,
    # when u1 = KP1*pi/2 accelerates joint 1 at ~280 rad/s2 and the held u lags the feedback), and
    # convergence as the step halves.
    q_err, qdot_err = errors[1e-3]
    assert q_err <= 5e-4 and qdot_err <= 6e-2
    assert errors[5e-4][0] <= 0.6 * q_err and errors[5e-4][1] <= 0.6 * qdot_err


def test_master_command_line_writes_a_result(plant_fmu, pid_fmu, tmp_path):
    out = tmp_path / "result.csv"
    result = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "fmu_cosim.py"), "--plant", str(plant_fmu), "--pid", str(pid_fmu),
         "--stop", "0.5", "--set", "pid.KP[1]=150", "--out", str(out)],
        check=True, capture_output=True, text=True)
    assert "t = 0.5" in result.stdout
    table = read_csv(out)
    assert len(table) == 501 and table.dtype.names[0] == "time"
    # KP[1] = 150 was used: u1(0) = 150*pi/2 (q = 0 at t = 0, no gravity on joint 1).
    assert abs(table["u[1]"][0] - 150 * np.pi / 2) < 1e-12
