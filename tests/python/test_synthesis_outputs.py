"""The synthesis' worst-case faults φ*(t) are an fmpy input file that reproduces the game.

`faultpid synthesize --mu` on a short engineering case writes `phi_star.csv`; it reads with
`fmpy.util.read_csv` (columns time, phi_p[1..3], phi_v[1..3], phi_a[1..3], one row per grid point),
the values fmpy's co-simulation master applies at the grid times are φ*(tᵢ), and replaying the file
through `faultpid simulate` with k* reproduces J_μ(k*, φ*) of result.json (an independent
simulation of the solver's answer).
"""

import json
import subprocess

import numpy as np
from fmpy.simulation import Input
from fmpy.util import read_csv

SHORT = """
[channels]
Fa = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
Fp = [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]]
Fv = [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]]
[horizon]
tf = 0.3
N = 300
[objective]
mu = 5000.0
Q = [[2000.0, 0.0, 0.0], [0.0, 50000.0, 0.0], [0.0, 0.0, 200000.0]]
"""


def test_phi_star_is_an_fmpy_input_file_that_reproduces_j_star(faultpid_bin, tmp_path):
    config = tmp_path / "short.toml"
    config.write_text(SHORT)
    out = tmp_path / "synth"
    subprocess.run(
        [str(faultpid_bin), "synthesize", "--no-plots", "--mu", "5000", "--config", str(config), "--out", str(out)],
        check=True, capture_output=True, text=True,
    )
    result = json.loads((out / "result.json").read_text())
    phi = read_csv(out / "phi_star.csv")
    names = ["time"] + [f"phi_{g}[{j}]" for g in "pva" for j in (1, 2, 3)]
    assert list(phi.dtype.names) == names
    assert len(phi) == 301
    # What a co-simulation master applies at each communication point tᵢ is φ*(tᵢ).
    kstar = np.genfromtxt(out / "trajectories" / "kstar_worst.csv", delimiter=",", names=True)
    t = phi["time"]
    matrix = np.column_stack([phi[n] for n in names[1:]]).T
    cols = [n.replace("[", "").replace("]", "") for n in names[1:]]
    for row in kstar:
        applied, _ = Input.interpolate(row["time"], t, matrix, after_event=True)
        assert np.allclose(applied, [row[c] for c in cols], rtol=0, atol=1e-15), row["time"]

    g = result["gains"]
    sim = tmp_path / "replay"
    subprocess.run(
        [str(faultpid_bin), "simulate", "--no-plots", "--config", str(config),
         "--kp", ",".join(map(str, g["kp"])), "--kd", ",".join(map(str, g["kd"])), "--ki", ",".join(map(str, g["ki"])),
         "--fault-csv", str(out / "phi_star.csv"), "--out", str(sim)],
        check=True, capture_output=True, text=True,
    )
    summary = json.loads((sim / "summary.json").read_text())
    assert abs(summary["J"] - result["J_star"]) <= 1e-9 * abs(result["J_star"])
