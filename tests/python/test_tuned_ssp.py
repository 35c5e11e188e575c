"""The SSP of `faultpid synthesize --fmu-out` (SystemStructure.ssd wiring plant and tuned PID, the
parameter set faultpid_loop.ssv with k* and the case's parameters, system inputs phi_* for the
faults) runs in `fmpy.ssp.simulate_ssp`, nominally and with φ* injected, and matches the fmpy
master (scripts/fmu_cosim.py) run with the same coupling (`jacobi`, fmpy.ssp's: every exchange one
step late) to rounding. Against the master's default feedthrough coupling it differs by that
one-step delay, O(H); the figure is printed."""

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd
from fmpy.util import read_csv

from fmu_helpers import load_master

master = load_master()
CHANNELS = [f"phi_{g}[{j}]" for g in "pva" for j in (1, 2, 3)]
SIGNALS = {"q": "plant", "qdot": "plant", "q_meas": "plant", "u": "pid"}


@pytest.mark.parametrize("case", ["paper", "engineering"])
@pytest.mark.parametrize("faults", [False, True], ids=["nominal", "phi_star"])
def test_ssp_runs_in_fmpy_and_matches_the_master(tuned, case, faults):
    t = tuned["cases"][case]
    ssd = read_ssd(str(t.ssp))  # validates against the SSP 1.0 schema
    (binding,) = ssd.system.parameterBindings
    (parameters,) = binding.parameterValues
    assert binding.source == "resources/faultpid_loop.ssv"
    values = {p.name: float(p.value) for p in parameters.parameters}
    g = t.result["gains"]
    assert [values[f"pid.KP[{j}]"] for j in (1, 2, 3)] == g["kp"]
    assert [values[f"pid.KD[{j}]"] for j in (1, 2, 3)] == g["kd"]
    assert [values[f"pid.KI[{j}]"] for j in (1, 2, 3)] == g["ki"]
    # The case's fault channels, every entry.
    for m in ("Fp", "Fv", "Fa"):
        matrix = t.result["config"]["channels"][m]
        assert [[values[f"plant.{m}[{a},{b}]"] for b in (1, 2, 3)] for a in (1, 2, 3)] == matrix, m
    inputs = {}
    if faults:
        phi = read_csv(t.phi_star)
        inputs = {c: (lambda time, c=c: float(np.interp(time, phi["time"], phi[c]))) for c in CHANNELS}
    tau, tf = t.result["integrator"]["tau"], t.result["integrator"]["tf"]
    ssp = simulate_ssp(str(t.ssp), stop_time=tf, step_size=tau, parameter_set=parameters, input=inputs)
    n = int(round(tf / tau))
    assert len(ssp) >= n
    plant_start, pid_start = master.read_parameters(t.ssv)
    kwargs = dict(step=tau, stop=tf, faults=t.phi_star if faults else None, plant_start=plant_start,
                  pid_start=pid_start)
    jacobi = master.cosimulate(t.plant, t.pid, coupling="jacobi", **kwargs)
    feedthrough = master.cosimulate(t.plant, t.pid, **kwargs)
    # fmpy.ssp records the values after the step from t_k at time t_k: compare with rows 1..n.
    diff = {}
    for s, comp in SIGNALS.items():
        cols = [f"{s}[{j}]" for j in (1, 2, 3)]
        a = np.column_stack([ssp[f"{comp}.{c}"][:n] for c in cols])
        diff[s] = (float(np.max(np.abs(a - np.column_stack([jacobi[c][1:n + 1] for c in cols])))),
                   float(np.max(np.abs(a - np.column_stack([feedthrough[c][1:n + 1] for c in cols])))))
    print(f"{case}, {'phi*' if faults else 'nominal'}: max |SSP - master| (jacobi, feedthrough): "
          + ", ".join(f"{s} {d[0]:.1e}, {d[1]:.1e}" for s, d in diff.items()))
    for s, (d_jacobi, d_feedthrough) in diff.items():
        assert d_jacobi <= 1e-9, s
    # The one-step delay (u = 0 on the first step: 1 ms of uncompensated gravity on joint 2) is a
    # real difference of the scheme; k* of the paper case barely corrects it (KP2 = 0.17).
    assert diff["q"][1] <= 5e-2
