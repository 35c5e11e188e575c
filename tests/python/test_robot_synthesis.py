"""The min–max synthesis on a URDF robot, end to end: the 2-link planar arm of examples/planar2.toml
at its full horizon, tuned FMUs and all.

One session fixture runs, as a user would:
  faultpid fmu build --config examples/planar2.toml --out fmu
  faultpid synthesize --config examples/planar2.toml --out synthesis --fmu-out tuned --fmu-from fmu
Then:
  * the result is `attained` with a certificate over every stage of the horizon;
  * the tuned plant + PID FMUs co-simulated by fmpy (scripts/fmu_cosim.py, feedthrough, H = τ, the
    bundle's parameter set) under φ* reproduce J_μ(k*, φ*) = J* to 1e-9 (relative), and J is
    recomputed here from the co-simulated columns with Pinocchio's gravity g(q̄) for the PID's
    compensation (v = u − g(q̄)), independently of faultpid's scorer;
  * every joint settles (2 % band of its step, the band faultpid reports) within the horizon, both
    nominally and under φ*, judged here on the co-simulated q(t), and the synthesis' own report
    says the same.
"""

import pathlib
import subprocess

import numpy as np
import pinocchio as pin
import pytest
from fmpy.util import read_csv

from conftest import Tuned
from fmu_helpers import load_master

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONFIG = ROOT / "examples" / "planar2.toml"
URDF = ROOT / "examples" / "planar2.urdf"
master = load_master()


@pytest.fixture(scope="module")
def planar2(faultpid_bin, tmp_path_factory):
    base = tmp_path_factory.mktemp("planar2")
    subprocess.run([str(faultpid_bin), "fmu", "build", "--config", str(CONFIG), "--out", str(base / "fmu")],
                   check=True, capture_output=True, text=True)
    done = subprocess.run(
        [str(faultpid_bin), "synthesize", "--config", str(CONFIG), "--no-plots", "--out", str(base / "synthesis"),
         "--fmu-out", str(base / "tuned"), "--fmu-from", str(base / "fmu")],
        capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    print(done.stdout.splitlines()[-1] if done.stdout else "")
    return Tuned("planar2", base / "synthesis", base / "tuned")


def cosimulate(b, faults):
    plant_start, pid_start = master.read_parameters(b.ssv)
    integ = b.result["integrator"]
    return master.cosimulate(b.plant, b.pid, step=integ["tau"], stop=integ["tf"], faults=faults,
                             plant_start=plant_start, pid_start=pid_start)


def settling_times(run, q0, q_ref, n):
    """2 % settling time per joint from the co-simulated q(t): the first grid time after which
    |q − q_ref| stays within 2 % of |q_ref − q0|; None when it is outside at the last point."""
    t = run["time"]
    out = []
    for j in range(n):
        err = np.abs(run[f"q[{j + 1}]"] - q_ref[j])
        outside = np.nonzero(err > 0.02 * abs(q_ref[j] - q0[j]))[0]
        if len(outside) == 0:
            out.append(float(t[0]))
        elif outside[-1] == len(t) - 1:
            out.append(None)
        else:
            out.append(float(t[outside[-1] + 1]))
    return out


def test_planar2_synthesis_is_attained_and_certified_over_the_whole_horizon(planar2):
    r = planar2.result
    steps = round(r["integrator"]["tf"] / r["integrator"]["tau"])
    print(f"status {r['status']}, mu_min {r['mu_min']:.6f}, J* {r['J_star']:.9f}, certificate {r['certificate']}")
    assert r["status"] == "attained"
    assert r["config"]["horizon"]["N"] == steps == 1000  # the example's full horizon
    assert r["certificate"]["concave"] is True
    assert r["certificate"]["stages"] == steps
    assert r["certificate"]["min_pivot"] > 0.0
    assert r["mu_star"] <= r["mu_min"]  # μ*(k*) below the certified level


def test_planar2_tuned_fmus_reproduce_j_star_under_phi_star(planar2):
    b = planar2
    r = b.result
    run = cosimulate(b, b.phi_star)
    csv = b.fmu / "cosim-worst.csv"
    master.write_csv(run, csv)
    j = master.score(csv, b.result_path, faults=b.phi_star)["cost"]["J"]
    rel = (j - r["J_star"]) / abs(r["J_star"])
    print(f"J_mu(k*, phi*) through the FMUs = {j:.12f}, synthesis J* = {r['J_star']:.12f}, relative {rel:+.2e}")
    assert abs(rel) <= 1e-9

    # The same J from the co-simulated columns, the PID's effort v = u − g(q̄) with Pinocchio's g.
    cfg = r["config"]
    n = 2
    model = pin.buildModelFromUrdf(str(URDF))
    if cfg["robot"].get("gravity") is not None:  # else Pinocchio's own default, (0, 0, −9.81)
        model.gravity.linear = np.array(cfg["robot"]["gravity"])
    data = model.createData()
    q_meas = np.column_stack([run[f"q_meas[{k}]"] for k in (1, 2)])
    grav = np.array([pin.computeGeneralizedGravity(model, data, qm).copy() for qm in q_meas])
    u = np.column_stack([run[f"u[{k}]"] for k in (1, 2)])
    q = np.column_stack([run[f"q[{k}]"] for k in (1, 2)])
    phi_t = read_csv(b.phi_star)
    chans = [f"phi_{g}[{k}]" for g in "pva" for k in (1, 2)]
    phi = np.column_stack([np.interp(run["time"], phi_t["time"], phi_t[c]) for c in chans])
    Q, R = np.array(cfg["objective"]["Q"]), np.array(cfg["objective"]["R"])
    q_hat = q - np.array(cfg["controller"]["q_ref"])
    v = u - grav
    tau, mu = r["integrator"]["tau"], r["mu"]
    m = len(run) - 1
    j_np = tau * float(np.sum(np.einsum("ij,jk,ik->i", q_hat[:m], Q, q_hat[:m])
                              + np.einsum("ij,jk,ik->i", v[:m], R, v[:m]) - mu * np.sum(phi[:m] ** 2, 1)))
    print(f"J from the columns with Pinocchio's gravity = {j_np:.12f} (relative {(j_np - j) / j:+.2e})")
    assert n == len(cfg["controller"]["q_ref"])
    assert abs(j_np - j) <= 1e-9 * abs(j)


def test_planar2_every_joint_settles_nominally_and_under_phi_star(planar2):
    b = planar2
    r = b.result
    cfg = r["config"]
    q0, q_ref = cfg["initial"]["q0"], cfg["controller"]["q_ref"]
    tf = r["integrator"]["tf"]
    kstar = next(c for c in r["comparison"] if c["label"] == "k*")
    for label, faults, reported in (("nominal", None, kstar["nominal"]), ("under phi*", b.phi_star, kstar["worst"])):
        run = cosimulate(b, faults)
        ts = settling_times(run, q0, q_ref, 2)
        print(f"{label}: 2 % settling from the co-simulation {ts}, reported {reported['settling_time_2pct']}")
        assert all(t is not None and t < tf for t in ts), f"{label}: a joint does not settle: {ts}"
        assert all(rep is not None for rep in reported["settling_time_2pct"])
        assert np.allclose(ts, reported["settling_time_2pct"], rtol=0, atol=1.5 * r["integrator"]["tau"])
