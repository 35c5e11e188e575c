"""The bundle of `faultpid synthesize --fmu-out` runs as it is, with nothing applied by the user:

* its three FMUs (faults → plant ↔ PID) through fmpy's low-level API, no parameter and no input
  set, feedthrough coupling at H = τ: the faults FMU plays φ* bit for bit and J_μ(k*, φ*) equals the
  synthesis' J* (≤ 1e-9 relative); with the faults FMU's one parameter `table = 0`, J(k*, 0) equals
  the synthesis' J_nominal;
* the SSP in `fmpy.ssp.simulate_ssp` with no `parameter_set` and no `input` is the same experiment
  under fmpy's Jacobi coupling (every connection one step late, all starting at 0): it matches this
  suite's Jacobi master to rounding, and its J_μ against J* is printed and bounded; the core
  library's one-sample-delay loop (`faultpid simulate --method sampled-delay`) computes it to
  rounding;
* a bundle tuned for a Jacobi master (`synthesize --method sampled-delay`, the one-sample-delay
  game) runs in `fmpy.ssp.simulate_ssp` as that game's loop: its J_μ is the game's J* less what the
  master cannot deliver at the first steps (a bound, measured and printed);
* the SSD and every SSV validate against the SSP 1.0 XSDs (shipped by pyssp-standard); every
  connection names both elements, and each component binds its own parameter set."""

import json
import pathlib
import re
import subprocess
import zipfile

import lxml.etree as etree
import numpy as np
import pytest
import pyssp_standard
from fmpy.ssp.simulation import simulate_ssp
from fmpy.util import read_csv

from fmu_helpers import Instance, load_master

master = load_master()
XSD = pathlib.Path(pyssp_standard.__file__).parent / "resources"
SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"


def score_run(t, run, tmp_path, name):
    """`faultpid fmu score` of a run whose faults came from the faults FMU (its phi_* columns)."""
    csv, phi = tmp_path / f"{name}.csv", tmp_path / f"{name}_phi.csv"
    master.write_csv(run, csv)
    master.write_faults_csv(run, phi)
    return master.score(csv, t.result_path, faults=phi)["cost"]["J"]


def ssp_gap(ssp, rust, n):
    """Largest difference in q, q' and u between an `fmpy.ssp` run and a `faultpid simulate`
    trajectory over n steps, relative to each signal's scale (at least 1). fmpy.ssp records, at
    row k, the values after the step from t_k: grid point k + 1."""
    worst = 0.0
    for signal, component in (("q", "plant"), ("qdot", "plant"), ("u", "pid")):
        for j in (1, 2, 3):
            c = f"{signal}[{j}]"
            scale = max(1.0, float(np.max(np.abs(rust[c]))))
            worst = max(worst, float(np.max(np.abs(ssp[f"{component}.{c}"][:n] - rust[c][1:n + 1]))) / scale)
    return worst


def delay_simulation(faultpid_bin, t, faults_csv, out):
    """`faultpid simulate --method sampled-delay` of a synthesis' case and k* under a fault table:
    (trajectory.csv, summary.json)."""
    gains = t.result["gains"]
    config = out.parent / f"{out.name}.toml"
    text = (t.synthesis / "config.toml").read_text()
    config.write_text(re.sub(r"(?m)^mu = .*$", f"mu = {t.result['mu']!r}", text))
    subprocess.run([str(faultpid_bin), "simulate", "--config", str(config), "--method", "sampled-delay",
                    "--kp", ",".join(map(repr, gains["kp"])), "--kd", ",".join(map(repr, gains["kd"])),
                    "--ki", ",".join(map(repr, gains["ki"])), "--fault-csv", str(faults_csv), "--no-plots",
                    "--out", str(out)], check=True, capture_output=True, text=True)
    return read_csv(out / "trajectory.csv"), json.loads((out / "summary.json").read_text())


@pytest.mark.parametrize("case", ["paper", "engineering"])
def test_the_three_fmus_with_nothing_applied_reproduce_j_star(tuned, case, tmp_path):
    t = tuned["cases"][case]
    tau, tf = t.result["integrator"]["tau"], t.result["integrator"]["tf"]
    run = master.cosimulate(t.plant, t.pid, step=tau, stop=tf, faults_fmu=t.faults)
    phi = read_csv(t.phi_star)
    channels = [c for c in phi.dtype.names if c != "time"]
    assert len(run) == len(phi)
    played = max(float(np.max(np.abs(run[c] - phi[c]))) for c in channels)
    assert played == 0.0, "the faults FMU plays phi_star.csv bit for bit at H = τ"
    j = score_run(t, run, tmp_path, "worst")
    nominal = master.cosimulate(t.plant, t.pid, step=tau, stop=tf, faults_fmu=t.faults,
                                faults_start={"table": 0})
    assert all(float(np.max(np.abs(nominal[c]))) == 0.0 for c in channels)
    j0 = score_run(t, nominal, tmp_path, "nominal")
    rel, rel0 = (j - t.result["J_star"]) / t.result["J_star"], (j0 - t.result["J_nominal"]) / t.result["J_nominal"]
    print(f"{case}: no parameter, no input: J_mu(k*, phi*) {j!r} vs J* {t.result['J_star']!r} ({rel:.1e}); "
          f"table = 0: J(k*, 0) {j0!r} vs {t.result['J_nominal']!r} ({rel0:.1e})")
    assert abs(rel) <= 1e-9 and abs(rel0) <= 1e-9
    # The bundle says which coupling it was tuned for (the sampled game: feedthrough at H = τ).
    assert json.loads((t.fmu / "tuning.json").read_text())["coupling"] == "feedthrough"


@pytest.mark.parametrize("case", ["paper", "engineering"])
def test_the_ssp_with_nothing_applied_is_the_worst_case_under_jacobi_coupling(tuned, case, tmp_path):
    t = tuned["cases"][case]
    tau, tf = t.result["integrator"]["tau"], t.result["integrator"]["tf"]
    ssp = simulate_ssp(str(t.ssp), stop_time=tf, step_size=tau)
    jacobi = master.cosimulate(t.plant, t.pid, step=tau, stop=tf, faults_fmu=t.faults, coupling="jacobi")
    n = int(round(tf / tau))
    assert len(ssp) >= n
    # fmpy.ssp records the values after the step from t_k at t_k: rows 1..n of the master.
    worst = 0.0
    for signal, component in (("q", "plant"), ("qdot", "plant"), ("u", "pid"), ("phi_p", "faults"),
                              ("phi_v", "faults"), ("phi_a", "faults")):
        for j in (1, 2, 3):
            c = f"{signal}[{j}]"
            worst = max(worst, float(np.max(np.abs(ssp[f"{component}.{c}"][:n] - jacobi[c][1:n + 1]))))
    j = score_run(t, jacobi, tmp_path, "jacobi")
    rel = (j - t.result["J_star"]) / t.result["J_star"]
    print(f"{case}: fmpy.ssp, no parameter set, no input: max |SSP - Jacobi master| {worst:.1e}; "
          f"J_mu under Jacobi coupling {j!r} vs J* {t.result['J_star']!r} ({rel:+.2e})")
    assert worst <= 1e-9
    # The game assumes the readings of t_i drive the command over [t_i, t_i+1); a Jacobi master
    # delivers them one step later and starts every connection at 0, so the plant steps once
    # with u = 0 — no gravity compensation: τ·gᵀRg = 1.18 of the paper case's small J* (6.14).
    # `faultpid simulate --method sampled-delay` computes this loop to rounding (the test below);
    # against the feedthrough game's J* this is a bound, not an equality.
    assert abs(rel) <= 0.25


def jacobi_table(phi_star, path):
    """The fault table under which `faultpid simulate --method sampled-delay` is fmpy's Jacobi run
    of the bundle. Its row i holds the faults of the delay loop's grid point i: the sensor faults
    of the readings at t_i and the actuator fault over step i. Under Jacobi coupling the plant
    steps from t_k with the faults FMU's output of t_k (row k of phi_star), except for the first
    step, which gets the connections' start value 0. The readings it returns at t_k carry the
    faults it stepped with, those of t_(k-1). So the readings of t_k carry the sensor faults of
    row k-1 (none for k <= 1), and step k takes the actuator faults of row k (none for k = 0)."""
    phi = read_csv(phi_star)
    names = [c for c in phi.dtype.names if c != "time"]
    rows = []
    for i, t in enumerate(phi["time"]):
        row = [float(t)]
        for c in names:
            if c.startswith("phi_a"):
                row.append(float(phi[c][i]) if i >= 1 else 0.0)
            else:
                row.append(float(phi[c][i - 1]) if i >= 2 else 0.0)
        rows.append(row)
    with open(path, "w") as f:
        f.write(",".join(["time"] + names) + "\n")
        for row in rows:
            f.write(",".join(repr(v) for v in row) + "\n")


@pytest.mark.parametrize("case", ["paper", "engineering"])
def test_the_one_sample_delay_loop_is_what_a_jacobi_master_runs(faultpid_bin, tuned, case, tmp_path):
    """`faultpid simulate --method sampled-delay` (the core library's one-sample-delay loop: the
    command over [t_i, t_i+1) from the readings of t_(i-1), zero over the first step) against
    `fmpy.ssp.simulate_ssp` of the bundle, under the same faults: the same trajectory and the
    same J_μ state and control terms, to rounding."""
    t = tuned["cases"][case]
    tau, tf = t.result["integrator"]["tau"], t.result["integrator"]["tf"]
    n = int(round(tf / tau))
    table = tmp_path / "jacobi_faults.csv"
    jacobi_table(t.phi_star, table)
    rust, summary = delay_simulation(faultpid_bin, t, table, tmp_path / "delay")
    ssp = simulate_ssp(str(t.ssp), stop_time=tf, step_size=tau)
    worst = ssp_gap(ssp, rust, n)
    jacobi = master.cosimulate(t.plant, t.pid, step=tau, stop=tf, faults_fmu=t.faults, coupling="jacobi")
    csv, phi = tmp_path / "jacobi.csv", tmp_path / "jacobi_phi.csv"
    master.write_csv(jacobi, csv)
    master.write_faults_csv(jacobi, phi)
    scored = master.score(csv, t.result_path, faults=phi)["cost"]
    terms = {k: (summary[k], scored[k]) for k in ("state", "control")}
    rel = {k: abs(a - b) / abs(b) for k, (a, b) in terms.items()}
    print(f"{case}: sampled-delay simulation vs fmpy.ssp: max |Δ| {worst:.1e} (relative to each signal's "
          f"scale); state {terms['state'][0]!r} vs {terms['state'][1]!r} ({rel['state']:.1e}), control "
          f"{terms['control'][0]!r} vs {terms['control'][1]!r} ({rel['control']:.1e}); the delay loop's "
          f"J_mu {summary['J']!r} vs the feedthrough game's J* {t.result['J_star']!r} "
          f"({(summary['J'] - t.result['J_star']) / t.result['J_star']:+.2e})")
    assert worst <= 1e-9
    assert rel["state"] <= 1e-9 and rel["control"] <= 1e-9
    # The fault energy: the score counts every fault the plant stepped with (rows 1 … N-1 of
    # phi_star); the delay loop's stages 0 … N-1 count the readings' faults of t_0 … t_(N-1), which
    # never include row N-1's sensor faults (they would reach a reading at t_N, after the horizon).
    phi_star = read_csv(t.phi_star)
    sensor = [c for c in phi_star.dtype.names if c.startswith(("phi_p", "phi_v"))]
    last_row = tau * sum(float(phi_star[c][n - 1]) ** 2 for c in sensor)
    energy = summary["fault_energy"], scored["fault_energy"]
    print(f"{case}: fault energy {energy[0]!r} (delay loop) vs {energy[1]!r} (score of the SSP's faults), "
          f"row N-1's sensor faults {last_row!r}")
    assert abs(energy[1] - last_row - energy[0]) <= 1e-9 * energy[1]


def delivered_table(phi_star, path):
    """φ* of the one-sample-delay game less what fmpy's SSP master cannot deliver: its connections
    start at 0, so the plant's first step gets no fault, and the readings of t_0 and t_1 carry none
    (row i < 2: no sensor faults; row 0: no actuator fault)."""
    phi = read_csv(phi_star)
    names = [c for c in phi.dtype.names if c != "time"]
    with open(path, "w") as f:
        f.write(",".join(["time"] + names) + "\n")
        for i, t in enumerate(phi["time"]):
            row = [float(t)] + [0.0 if i < (1 if c.startswith("phi_a") else 2) else float(phi[c][i]) for c in names]
            f.write(",".join(repr(v) for v in row) + "\n")


@pytest.mark.parametrize("case", ["paper", "engineering"])
def test_a_bundle_tuned_for_jacobi_runs_its_game_in_fmpy_ssp(faultpid_bin, tuned_jacobi, case, tmp_path):
    """`synthesize --method sampled-delay --fmu-out`: the bundle records coupling = jacobi, and
    `fmpy.ssp.simulate_ssp` of it with no parameter set and no input runs the one-sample-delay
    game's worst case: the trajectory of the core's delay loop under φ* less what the master
    cannot deliver (rounding), and J_μ within a stated bound of the game's J*."""
    t = tuned_jacobi[case]
    tau, tf = t.result["integrator"]["tau"], t.result["integrator"]["tf"]
    n = int(round(tf / tau))
    record = json.loads((t.fmu / "tuning.json").read_text())
    assert record["coupling"] == "jacobi"
    # The game's answer, by an independent simulation of its loop under φ* itself.
    _, game = delay_simulation(faultpid_bin, t, t.phi_star, tmp_path / "game")
    rel_game = abs(game["J"] - t.result["J_star"]) / abs(t.result["J_star"])
    # The SSP as a user runs it: nothing applied.
    ssp = simulate_ssp(str(t.ssp), stop_time=tf, step_size=tau)
    table = tmp_path / "delivered.csv"
    delivered_table(t.phi_star, table)
    rust, delivered = delay_simulation(faultpid_bin, t, table, tmp_path / "delivered")
    worst = ssp_gap(ssp, rust, n)
    jacobi = master.cosimulate(t.plant, t.pid, step=tau, stop=tf, faults_fmu=t.faults, coupling="jacobi")
    scored = score_run(t, jacobi, tmp_path, "jacobi")
    rel = (delivered["J"] - t.result["J_star"]) / t.result["J_star"]
    rel_scored = (scored - t.result["J_star"]) / t.result["J_star"]
    print(f"{case} (tuned for Jacobi): J_mu(k*, phi*) of the delay loop {game['J']!r} vs J* {t.result['J_star']!r} "
          f"({rel_game:.1e}); fmpy.ssp vs the delay loop under the delivered faults: max |Δ| {worst:.1e}; "
          f"J_mu of the SSP run {delivered['J']!r} ({rel:+.2e} against J*), as `fmu score` counts it "
          f"{scored!r} ({rel_scored:+.2e})")
    assert rel_game <= 1e-9
    assert worst <= 1e-9
    # The SSP's faults are φ* less the first two readings' sensor faults and the first step's
    # actuator fault: a feasible fault path of the game, so its J_μ cannot exceed the certified
    # maximum J*; measured −8.3e-4 (paper) and −6.8e-4 (engineering) below it.
    assert delivered["J"] <= t.result["J_star"] * (1 + 1e-12)
    assert abs(rel) <= 2e-3 and abs(rel_scored - rel) <= 1e-9


def validate(xml_bytes, xsd):
    schema = etree.XMLSchema(etree.parse(str(XSD / xsd)))
    doc = etree.fromstring(xml_bytes)
    assert schema.validate(doc), schema.error_log
    return doc


@pytest.mark.parametrize("case", ["paper", "engineering"])
def test_ssd_and_ssv_are_schema_valid_and_portable(tuned, case):
    t = tuned["cases"][case]
    with zipfile.ZipFile(t.ssp) as z:
        names = set(z.namelist())
        ssd = validate(z.read("SystemStructure.ssd"), "SystemStructureDescription.xsd")
        ns = {"ssd": SSD_NS}
        components = ssd.findall(".//ssd:Component", ns)
        assert [c.get("name") for c in components] == ["faults", "plant", "pid"]
        for c in components:
            assert c.get("source") in names
            (binding,) = c.findall("ssd:ParameterBindings/ssd:ParameterBinding", ns)
            validate(z.read(binding.get("source")), "SystemStructureParameterValues.xsd")
        assert ssd.find("ssd:System/ssd:Connectors", ns) is None, "no system-level connectors"
        connections = ssd.findall(".//ssd:Connection", ns)
        assert len(connections) == 9 + 6 + 3
        assert all(c.get("startElement") and c.get("endElement") for c in connections)
        pid = z.read("resources/pid.ssv").decode()
        for j, k in enumerate(t.result["gains"]["kp"], 1):
            assert f'name="KP[{j}]"><ssv:Real value="{k!r}"/>' in pid
    validate(t.ssv.read_bytes(), "SystemStructureParameterValues.xsd")
    print(f"{case}: SSD, 3 component SSVs and {t.ssv.name} valid against the SSP 1.0 XSDs; "
          f"{len(connections)} connections, each with both elements")


@pytest.mark.parametrize("steps_per_sample", [1, 2, 0.5], ids=["H=tau", "H=tau/2", "H=2tau"])
def test_faults_fmu_alone_holds_phi_star(tuned, steps_per_sample):
    """The engineering bundle's faults FMU alone against phi_star.csv: at every communication
    point t_k the row of the last sample time <= t_k (H = τ: every row, bit for bit)."""
    t = tuned["cases"]["engineering"]
    tau, tf = t.result["integrator"]["tau"], t.result["integrator"]["tf"]
    h = tau / steps_per_sample
    phi = read_csv(t.phi_star)
    channels = [c for c in phi.dtype.names if c != "time"]
    c = master.Component(t.faults, "faults")
    try:
        c.fmu.setupExperiment(startTime=0.0, stopTime=tf)
        c.fmu.enterInitializationMode()
        c.fmu.exitInitializationMode()
        time, worst, points = 0.0, 0.0, 0
        while time <= tf + 1e-12:
            row = int(np.floor(time / tau + 1e-6))
            got = c.get(channels)
            worst = max(worst, max(abs(g - phi[ch][row]) for g, ch in zip(got, channels)))
            points += 1
            if time + h > tf + 1e-12:
                break
            c.fmu.doStep(currentCommunicationPoint=time, communicationStepSize=h)
            time += h  # accumulated, as fmpy.ssp does
    finally:
        c.close()
    print(f"H = {h:g}: {points} communication points, max |phi - held phi*| = {worst}")
    assert worst == 0.0


BAD_TABLES = {
    "wrong column": ("time,phi_q[1]\n0,1\n", "unknown column `phi_q[1]`"),
    "more joints than the robot": ("time,phi_p[4]\n0,1\n", "unknown column `phi_p[4]`"),
    "non-monotonic time": ("time,phi_p[1]\n0,1\n0.2,2\n0.1,3\n", "time must not decrease"),
    "non-finite time": ("time,phi_p[1]\n0,1\ninf,2\n", "time is not finite"),
}


@pytest.mark.parametrize("bad", list(BAD_TABLES), ids=list(BAD_TABLES))
def test_a_bad_fault_table_fails_the_packaging_and_writes_nothing(faultpid_bin, tmp_path, bad):
    import subprocess

    text, needle = BAD_TABLES[bad]
    table = tmp_path / "faults.csv"
    table.write_text(text)
    out = tmp_path / "fmu"
    run = subprocess.run([str(faultpid_bin), "fmu", "build", "--faults", str(table), "--out", str(out)],
                         capture_output=True, text=True)
    print(f"{bad}: {run.stderr.strip().splitlines()[-1]}")
    assert run.returncode != 0
    assert str(table) in run.stderr and needle in run.stderr
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize("bad", list(BAD_TABLES), ids=list(BAD_TABLES))
def test_a_bad_fault_table_inside_the_fmu_fails_instantiation(tuned, tmp_path, bad):
    """A table that reaches the FMU anyway (edited inside the archive) is refused by
    fmi2Instantiate, with the problem in the FMU's log."""
    text, needle = BAD_TABLES[bad]
    t = tuned["cases"]["paper"]
    edited = tmp_path / "faultpid_faults.fmu"
    with zipfile.ZipFile(t.faults) as src, zipfile.ZipFile(edited, "w") as dst:
        for item in src.infolist():
            data = text.encode() if item.filename == "resources/faults.csv" else src.read(item.filename)
            dst.writestr(item, data)
    fmu = Instance(edited, name="faults")
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate()
    messages = [m for _, _, m in fmu.messages]
    fmu.close()
    print(f"{bad}: {messages}")
    assert any("resources/faults.csv" in m and needle in m for m in messages)


def test_faults_fmu_in_model_exchange_through_fmpy_holds_phi_star(tuned):
    """fmpy's model-exchange driver on the engineering bundle's faults FMU (first 50 ms, output
    interval τ/2): it stops at every announced time event, and every recorded value is the held
    row. (Outputs are a function of time alone: the row fmpy records just before an event's
    iteration already shows the new sample — docs/fmus.md, "The faults FMU".)"""
    from fmpy import simulate_fmu

    t = tuned["cases"]["engineering"]
    tau = t.result["integrator"]["tau"]
    phi = read_csv(t.phi_star)
    channels = [c for c in phi.dtype.names if c != "time"]
    run = simulate_fmu(str(t.faults), fmi_type="ModelExchange", stop_time=50 * tau, output_interval=tau / 2,
                       solver="Euler", step_size=tau / 2)
    rows = np.floor(run["time"] / tau + 1e-6).astype(int)
    worst = max(float(np.max(np.abs(run[c] - phi[c][rows]))) for c in channels)
    events = int(np.sum(np.diff(run["time"]) == 0.0))
    print(f"ME, fmpy Euler: {len(run)} rows, {events} event instants recorded twice, max |phi - held phi*| = {worst}")
    assert worst == 0.0
    assert events == 50, "one event per sample time after 0 within 50 τ"
