"""The SSP of `faultpid synthesize --fmu-out` (SystemStructure.ssd wiring faults → plant ↔ tuned PID,
each component with its own parameter set) runs in `fmpy.ssp.simulate_ssp`, nominally (the faults
FMU's `table = 0`, the one parameter that switches φ* off) and as shipped (φ*), and matches the fmpy
master (scripts/fmu_cosim.py) run with the same coupling (`jacobi`, fmpy.ssp's: every exchange one
step late) to rounding. Against the master's default feedthrough coupling it differs by that
one-step delay, O(H); the figure is printed."""

from types import SimpleNamespace

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd

from fmu_helpers import load_master

master = load_master()
SIGNALS = {"q": "plant", "qdot": "plant", "q_meas": "plant", "u": "pid"}


@pytest.mark.parametrize("case", ["paper", "engineering"])
@pytest.mark.parametrize("faults", [False, True], ids=["nominal", "phi_star"])
def test_ssp_runs_in_fmpy_and_matches_the_master(tuned, case, faults):
    t = tuned["cases"][case]
    ssd = read_ssd(str(t.ssp))  # validates against the SSP 1.0 schema
    bindings = {c.name: [b.source for b in c.parameterBindings] for c in ssd.system.elements}
    assert bindings == {c: [f"resources/{c}.ssv"] for c in ("faults", "plant", "pid")}
    assert not ssd.system.parameterBindings, "no system-level binding"
    # fmpy applies no binding of its own: a parameter set is the way to switch φ* off here.
    nominal = SimpleNamespace(parameters=[SimpleNamespace(name="faults.table", value=0)])
    tau, tf = t.result["integrator"]["tau"], t.result["integrator"]["tf"]
    ssp = simulate_ssp(str(t.ssp), stop_time=tf, step_size=tau, parameter_set=None if faults else nominal)
    n = int(round(tf / tau))
    assert len(ssp) >= n
    kwargs = dict(step=tau, stop=tf, faults_fmu=t.faults, faults_start=None if faults else {"table": 0})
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
    # real difference of the scheme; k* of the paper case barely corrects it.
    assert diff["q"][1] <= 5e-2
