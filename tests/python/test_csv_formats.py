"""The CSV files faultpid writes and reads are fmpy's input-file format, with fmpy's semantics.

* the trajectory CSV reads with `fmpy.util.read_csv`, and the objective recomputed from its
  columns with numpy equals the J of the summary (an independent check of the cost accounting);
* a fault table replayed by `faultpid simulate --fault-csv` yields, at every grid time, exactly
  the value fmpy's co-simulation master would apply (`fmpy.simulation.Input.interpolate` with
  `after_event=True`).
"""

import numpy as np
from fmpy.simulation import Input
from fmpy.util import read_csv

G = 9.81
M2_PLUS_M3 = 3.5
Q_REF = np.array([np.pi / 2, 0.2, 0.1])


def columns(traj, prefix):
    return np.column_stack([traj[f"{prefix}[{j}]"] for j in (1, 2, 3)])


def test_trajectory_csv_reads_in_fmpy_and_reproduces_the_objective(simulate, tmp_path):
    config = tmp_path / "mu.toml"
    config.write_text("[objective]\nmu = 2.5\nQ = [[4, 0, 0], [0, 1, 0], [0, 0, 1]]\n")
    out, summary = simulate(
        "--config", config,
        "--fault", "bias:channel=p2,value=0.02,onset=0.5",
        "--fault", "noise:channel=v1,sigma=0.03,cutoff=15,seed=4",
    )
    traj = read_csv(out / "trajectory.csv")
    assert traj.dtype.names[0] == "time"
    assert len(traj) == summary["integrator"]["N"] + 1
    tau = summary["integrator"]["tau"]
    assert np.allclose(np.diff(traj["time"]), tau, rtol=0, atol=1e-12)

    q, qhat = columns(traj, "q"), columns(traj, "qhat")
    assert np.allclose(q - Q_REF, qhat, rtol=0, atol=1e-12)
    phi = np.column_stack([columns(traj, "phi_p"), columns(traj, "phi_v"), columns(traj, "phi_a")])
    # v = u − g(q̄): the PID part of the command; g of this robot is constant.
    v = columns(traj, "u") - np.array([0.0, G * M2_PLUS_M3, 0.0])
    stages = slice(0, len(traj) - 1)
    weights_q = np.array([4.0, 1.0, 1.0])
    state = tau * np.sum(weights_q * qhat[stages] ** 2)
    control = tau * np.sum(v[stages] ** 2)
    energy = tau * np.sum(phi[stages] ** 2)
    j = state + control - 2.5 * energy
    assert abs(state - summary["state"]) <= 1e-9 * summary["state"]
    assert abs(control - summary["control"]) <= 1e-9 * summary["control"]
    assert abs(energy - summary["fault_energy"]) <= 1e-9 * summary["fault_energy"]
    assert abs(j - summary["J"]) <= 1e-9 * abs(summary["J"])
    assert summary["mu"] == 2.5


def test_fault_table_is_applied_as_fmpy_applies_an_input_file(simulate, tmp_path):
    table = tmp_path / "phi.csv"
    # A ramp, a step at t = 0.6 (repeated time), samples off the grid, hold after the last row.
    table.write_text(
        "time,phi_p[1],phi_v[2],phi_a[3]\n"
        "0.1,0.0,1.0,-2.0\n"
        "0.3337,0.05,0.5,0.0\n"
        "0.6,0.05,0.0,1.0\n"
        "0.6,-0.02,0.25,1.0\n"
        "1.2345,0.01,0.0,3.0\n"
    )
    out, _ = simulate("--fault-csv", table)
    traj = read_csv(out / "trajectory.csv")
    signals = read_csv(table)
    names = ["phi_p[1]", "phi_v[2]", "phi_a[3]"]
    t = signals["time"]
    matrix = np.stack([signals[n] for n in names])
    for row in traj:
        expected, _ = Input.interpolate(row["time"], t, matrix, after_event=True)
        got = np.array([row[n] for n in names])
        assert np.allclose(got, expected, rtol=0, atol=1e-15), (row["time"], got, expected)
    # The channels the table does not name stay zero.
    for other in ["phi_p[2]", "phi_v[1]", "phi_a[1]"]:
        assert np.all(traj[other] == 0.0)
