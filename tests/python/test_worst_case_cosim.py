"""The worst case holds through the FMUs: plant FMU + tuned PID FMU co-simulated by fmpy
(scripts/fmu_cosim.py, feedthrough coupling, H = τ) with φ* injected reproduces the synthesis'
J_μ(k*, φ*) to rounding (1e-12 relative), and no other fault — every scenario of the fault library at
several energies, random signals, perturbations of φ* — scores above it beyond 1e-9 relative. (A probe
near the maximiser falls below J* by ≈ μ_eff·‖δ‖²: for the closest probes here, 0.95·φ* and 1.05·φ*,
measured 8.0e-5 (paper) and 2.7e-5 (engineering) of J*; the former allowance of 1e-3 could not fail.)

The synthesis runs the `sampled` game: the PID samples the readings at each grid point and holds
its command (and its integrator's rate) over the step, the plant moves by RK4 under it. That is
what the FMUs compute when co-simulated at H = τ with the plant's `integrator = 2` (the bundle's
plant carries it as its default; the tests here also apply the bundle's parameter set), so the
only differences left are rounding (docs/fmus.md, "The FMUs and
the game")."""

import json
import subprocess

import numpy as np
import pytest
from fmpy.util import read_csv

from fmu_helpers import load_master

master = load_master()
# "No fault beats φ*": above the co-simulation's rounding (1e-12) and far below the gap μ_eff·‖δ‖² of
# the closest probe (printed by the test).
TOL = 1e-9
CHANNELS = [f"phi_{g}[{j}]" for g in "pva" for j in (1, 2, 3)]


def cosim_score(t, faults, tmp_path, name):
    plant_start, _ = master.read_parameters(t.ssv)
    run = master.cosimulate(t.plant, t.pid, step=t.result["integrator"]["tau"], stop=t.result["integrator"]["tf"],
                            faults=faults, plant_start=plant_start)
    csv = tmp_path / f"{name}.csv"
    master.write_csv(run, csv)
    return master.score(csv, t.result_path, faults=faults), run


def write_faults(path, times, phi):
    np.savetxt(path, np.column_stack([times, phi]), delimiter=",", header=",".join(["time"] + CHANNELS),
               comments="", fmt="%.17g")
    return path


def energy(phi, tau):
    return tau * float(np.sum(phi[:-1] ** 2))


def library_faults(faultpid_bin, t, specs, tmp_path, name):
    """φ(tᵢ) of a library scenario as the Rust engine produces it along k*'s trajectory (gain drops
    and dropouts depend on the state); returned as an (N+1)×9 array."""
    g = t.result["gains"]
    out = tmp_path / f"sim-{name}"
    cmd = [str(faultpid_bin), "simulate", "--no-plots", "--config", str(t.synthesis / "config.toml"),
           "--kp", ",".join(map(repr, g["kp"])), "--kd", ",".join(map(repr, g["kd"])),
           "--ki", ",".join(map(repr, g["ki"])), "--out", str(out)]
    for s in specs:
        cmd += ["--fault", s]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    traj = read_csv(out / "trajectory.csv")
    return traj["time"], np.column_stack([traj[c] for c in CHANNELS])


def scenarios(case, tmp_path):
    s = [
        ("bias p1", ["bias:channel=p1,value=1,onset=0.5"]),
        ("bias v2", ["bias:channel=v2,value=1,onset=0.2"]),
        ("drift p3", ["drift:channel=p3,rate=1,onset=0.3"]),
        ("drift v1", ["drift:channel=v1,rate=1"]),
        ("gain-drop p1", ["gain-drop:channel=p1,rho=0.3,onset=0.5"]),
        ("gain-drop v3", ["gain-drop:channel=v3,rho=0.5,onset=0.1"]),
        ("dropout p2 freeze", ["dropout:channel=p2,mode=freeze,start=0.1,duration=0.1,period=0.4,count=4"]),
        ("dropout v1 zero", ["dropout:channel=v1,mode=zero,start=0.05,duration=0.2"]),
        ("noise p1+v2", ["noise:channel=p1,sigma=1,cutoff=20,seed=1", "noise:channel=v2,sigma=1,cutoff=50,seed=2"]),
    ]
    table = tmp_path / "steps.csv"
    table.write_text("time,phi_p[2],phi_v[3]\n0,0,0\n0.3,0,0\n0.3,1,0\n0.9,1,-1\n1.4,-0.5,-1\n2,-0.5,0.2\n")
    s.append(("table", [f"table:path={table}"]))
    if case == "engineering":  # the actuator channel is active (Fa = I)
        s += [
            ("bias a1", ["bias:channel=a1,value=1,onset=0.3"]),
            ("noise a2+a3", ["noise:channel=a2,sigma=1,cutoff=10,seed=3", "noise:channel=a3,sigma=1,cutoff=5,seed=4"]),
            ("drift a3 + bias p1", ["drift:channel=a3,rate=1,onset=0.5", "bias:channel=p1,value=1"]),
        ]
    return s


@pytest.mark.parametrize("case", ["paper", "engineering"])
def test_cosimulated_worst_case_reproduces_the_synthesis_j(tuned, case, tmp_path):
    t = tuned["cases"][case]
    s, run = cosim_score(t, t.phi_star, tmp_path, "worst")
    j, j_star = s["cost"]["J"], t.result["J_star"]
    rel = (j - j_star) / abs(j_star)
    print(f"{case}: J_mu(k*, phi*) co-simulated through the FMUs (H = tau) = {j:.9f}, synthesis {j_star:.9f}, "
          f"relative {rel:+.3e}")
    # The sampled game is the co-simulation, step for step: what is left is rounding.
    assert abs(rel) <= 1e-12
    # The scorer (faultpid fmu score) against an independent numpy evaluation of the same columns.
    cfg = t.result["config"]
    q = np.column_stack([run[f"q[{j}]"] for j in (1, 2, 3)])
    u = np.column_stack([run[f"u[{j}]"] for j in (1, 2, 3)])
    phi_t = read_csv(t.phi_star)
    phi = np.column_stack([np.interp(run["time"], phi_t["time"], phi_t[c]) for c in CHANNELS])
    fp, fv, fa = (np.array(cfg["channels"][m]) for m in ("Fp", "Fv", "Fa"))
    r = cfg["robot"]["cylindrical"]
    grav = np.array([0.0, r["g"] * (r["m2"] + r["m3"]), 0.0])  # constant for this robot
    q_hat = q - np.array(cfg["controller"]["q_ref"])
    v = u - grav
    Q, R, tau, mu = np.array(cfg["objective"]["Q"]), np.array(cfg["objective"]["R"]), t.result["integrator"]["tau"], \
        t.result["mu"]
    n = len(run) - 1
    j_np = tau * float(np.sum(np.einsum("ij,jk,ik->i", q_hat[:n], Q, q_hat[:n])
                              + np.einsum("ij,jk,ik->i", v[:n], R, v[:n]) - mu * np.sum(phi[:n] ** 2, 1)))
    assert abs(j_np - j) <= 1e-10 * abs(j)
    applied = u + phi[:, 6:9] @ fa.T
    assert np.allclose(s["performance"]["peak_torque"], np.max(np.abs(applied), 0), rtol=1e-14, atol=0)
    # The plant FMU's sensor channels are the model's q̄ = q + Fp·φp, q̄̇ = q̇ + Fv·φv at every
    # communication point (rounding of one product and one sum).
    qdot = np.column_stack([run[f"qdot[{j}]"] for j in (1, 2, 3)])
    q_meas = np.column_stack([run[f"q_meas[{j}]"] for j in (1, 2, 3)])
    qdot_meas = np.column_stack([run[f"qdot_meas[{j}]"] for j in (1, 2, 3)])
    fault_p, fault_v = phi[:, 0:3] @ fp.T, phi[:, 3:6] @ fv.T
    err_p = np.max(np.abs(q_meas - (q + fault_p)))
    err_v = np.max(np.abs(qdot_meas - (qdot + fault_v)))
    # A few ulps of the largest term (the paper case's φ* at its tiny floor μ is large).
    scale_p = max(np.max(np.abs(q)), np.max(np.abs(fault_p)), 1.0)
    scale_v = max(np.max(np.abs(qdot)), np.max(np.abs(fault_v)), 1.0)
    ulp = np.finfo(float).eps
    print(f"{case}: readings vs q + Fp·φp, q̇ + Fv·φv: max |error| {err_p:.2e}, {err_v:.2e} "
          f"({err_p / (ulp * scale_p):.1f}, {err_v / (ulp * scale_v):.1f} ulps of {scale_p:.3g}, {scale_v:.3g})")
    assert err_p <= 8 * ulp * scale_p and err_v <= 8 * ulp * scale_v


@pytest.mark.parametrize("case", ["paper", "engineering"])
def test_no_library_or_random_fault_beats_phi_star_through_the_fmus(tuned, faultpid_bin, case, tmp_path):
    t = tuned["cases"][case]
    tau, j_star = t.result["integrator"]["tau"], t.result["J_star"]
    phi_t = read_csv(t.phi_star)
    times = phi_t["time"]
    phi_star = np.column_stack([phi_t[c] for c in CHANNELS])
    e_star = energy(phi_star, tau)
    active = 9 if case == "engineering" else 6
    runs = []
    # Every scenario of the fault library, scaled to 1/4, 1 and 4 times the energy of φ*.
    for name, specs in scenarios(case, tmp_path):
        _, phi = library_faults(faultpid_bin, t, specs, tmp_path, name.replace(" ", "_"))
        e = energy(phi, tau)
        assert e > 0, name
        for f in (0.5, 1.0, 2.0):
            runs.append((f"{name} (energy {f * f:g}·E*)", phi * f * np.sqrt(e_star / e)))
    runs.append(("none", np.zeros_like(phi_star)))
    rng = np.random.default_rng(20261214)
    # Random smooth signals on the active channels (5 sinusoids each, 0.2–20 Hz).
    for k in range(6):
        phi = np.zeros_like(phi_star)
        for c in range(active):
            f = rng.uniform(0.2, 20.0, 5)
            a = rng.normal(size=5)
            p = rng.uniform(0, 2 * np.pi, 5)
            phi[:, c] = np.sin(2 * np.pi * np.outer(times, f) + p) @ a
        scale = rng.choice([0.5, 1.0, 2.0])
        runs.append((f"random #{k} (energy {scale:g}·E*)", phi * np.sqrt(scale * e_star / energy(phi, tau))))
    # Near φ*: random perturbations and points on its ray.
    for k, share in enumerate((0.01, 0.05, 0.2, 0.5)):
        d = np.zeros_like(phi_star)
        d[:, :active] = np.cumsum(rng.normal(size=(len(times), active)), 0)  # random walks
        d -= d.mean(0)
        runs.append((f"φ* + δ, |δ|² = {share:g}·E*", phi_star + d * np.sqrt(share * e_star / energy(d, tau))))
    for alpha in (0.8, 0.95, 1.05, 1.25):
        runs.append((f"{alpha:g}·φ*", alpha * phi_star))
    scores = []
    for k, (name, phi) in enumerate(runs):
        faults = write_faults(tmp_path / f"faults-{k}.csv", times, phi)
        s, _ = cosim_score(t, faults, tmp_path, f"run-{k}")
        scores.append((s["cost"]["J"], name))
    worst_j, worst_name = max(scores)
    print(f"{case}: {len(scores)} co-simulated faults; J_mu(k*, phi*) = {j_star:.6f}; largest other J_mu "
          f"{worst_j:.6f} ({worst_name}), ratio {worst_j / j_star:.6f}, margin (J* − J)/J* = "
          f"{(j_star - worst_j) / abs(j_star):.3e} against an allowance of {TOL:g}")
    for j, name in sorted(scores, reverse=True)[:3]:
        print(f"    {j:14.6f}  {name}")
    assert worst_j <= j_star + TOL * abs(j_star), worst_name


def test_mu_star_along_its_direction_through_the_engine_and_the_fmus(tuned, faultpid_bin, tmp_path):
    """directions/<k>_mu_star.csv is the Lanczos direction d of μ*(k) (unit energy). The second
    difference D(ε) = (J₀(εd) + J₀(−εd) − 2J₀(0))/(2ε²) of the performance part is d's Rayleigh quotient
    plus O(ε²) from the nonlinear dynamics; the Ritz value Lanczos reports is the Rayleigh quotient of
    its Ritz vector, so D → μ*(k) as ε → 0 whether or not Lanczos converged. Checked at the
    second difference's own precision: the Richardson value (4D(ε/2) − D(ε))/3 (error O(ε⁴)) against
    Lanczos, with D(ε) − D(ε/2) (= ¾ of D(ε)'s error) as the scale. Through the FMUs (the report's
    column) the same second difference equals the engine's to rounding: a consistency check of the
    FMU wrapping (same vector, same loop), not an independent estimate of μ*."""
    t = tuned["cases"]["engineering"]
    tau = t.result["integrator"]["tau"]
    eps = 0.1

    def simulate_perf(g, faults, out):
        subprocess.run([str(faultpid_bin), "simulate", "--no-plots", "--config", str(t.synthesis / "config.toml"),
                        "--kp", ",".join(map(repr, g["kp"])), "--kd", ",".join(map(repr, g["kd"])),
                        "--ki", ",".join(map(repr, g["ki"])), "--fault-csv", str(faults), "--out", str(out)],
                       check=True, capture_output=True)
        s = json.loads((out / "summary.json").read_text())
        return s["state"] + s["control"]

    def second_difference(p_plus, p_minus, p_zero, e):
        return (p_plus + p_minus - 2 * p_zero) / (2 * e ** 2)

    for stem, k in (("k0", 0), ("paper", 1), ("kstar", 2)):
        d = read_csv(t.synthesis / "directions" / f"{stem}_mu_star.csv")
        phi = np.column_stack([d[c] for c in CHANNELS])
        assert energy(phi, tau) == pytest.approx(1.0, rel=1e-12)
        g = t.result["comparison"][k]["gains"]
        engine, p_fmu = {}, []
        for e in (eps, eps / 2):
            p = []
            for sign in (1, -1, 0):
                faults = write_faults(tmp_path / f"{stem}-{e}-{sign}.csv", d["time"], sign * e * phi)
                p.append(simulate_perf(g, faults, tmp_path / f"sim-{stem}-{e}-{sign}"))
                if stem == "kstar" and e == eps:
                    p_fmu.append(cosim_score(t, faults, tmp_path, f"probe-{sign}")[0]["cost"]["J"]
                                 + t.result["mu"] * e ** 2 * abs(sign))
            engine[e] = second_difference(*p, e)
        lanczos = t.result["comparison"][k]["mu_star"]
        richardson = (4 * engine[eps / 2] - engine[eps]) / 3
        scale = abs(engine[eps] - engine[eps / 2])
        print(f"engineering, {stem}: mu* Lanczos {lanczos:.12g}; second difference D(0.1) {engine[eps]:.12g}, "
              f"D(0.05) {engine[eps / 2]:.12g}, Richardson {richardson:.12g}: |Richardson − Lanczos| "
              f"{abs(richardson - lanczos):.2e}, |D(0.1) − D(0.05)| {scale:.2e}")
        # D(ε) is within its truncation error of the Ritz value (a bit of slack for the O(ε⁴) rest) ...
        assert abs(engine[eps] - lanczos) <= 2.0 * (4 / 3) * scale + 1e-9 * lanczos
        # ... and the extrapolated value is an order of ε² closer.
        assert abs(richardson - lanczos) <= 0.1 * scale + 1e-9 * lanczos
        if p_fmu:
            fmu = second_difference(*p_fmu, eps)
            rel = (fmu - engine[eps]) / engine[eps]
            print(f"engineering, {stem}: second difference through the FMUs {fmu:.12g}, relative to the engine's "
                  f"{rel:+.2e}")
            # J agrees to ~1e-15 relative; the second difference divides differences of J ≈ 1500 by
            # 2ε² = 0.02, so the rounding is amplified ~1e5 times.
            assert abs(rel) <= 1e-9
