#!/usr/bin/env python3
"""The main job's report: K0, the paper's gains and k* side by side, each figure measured twice —
by co-simulating the FMUs through fmpy and by the Rust engine (the closed loop in the discretisation
the synthesis optimises: the sampled-data loop of `--method sampled`, which the FMUs run).

Inputs (as scripts/main-job.sh lays them out under OUT):
  OUT/fmu/                        the untuned FMUs (faultpid fmu build)
  OUT/synthesis-<case>/           faultpid synthesize --case <case> (result.json, phi_star.csv,
                                  trajectories/, directions/)
  OUT/tuned-<case>/               its --fmu-out bundle (tuned PID FMU, plant, .ssv, .ssp, phi_star.csv)
Outputs: OUT/report.md (Markdown, plots referenced), OUT/report.json (every number), and
OUT/report/<case>/ (co-simulation CSVs, scores, plots FMU vs engine).

Per case and gain set k ∈ {K0, paper, k*}:
  * FMU side: scripts/fmu_cosim.py (feedthrough coupling, H = τ) with the case's parameters from
    the SSP parameter set; K0 and the paper's gains are given to the untuned PID FMU as start
    values, k* is what the tuned PID FMU carries (no gain start values). Runs: nominal, under φ*
    (the worst case of k*), and under ±ε·d with d the direction of μ*(k) (unit energy, from the
    synthesis' Lanczos), whose second difference (P(εd) + P(−εd) − 2P(0))/(2ε²) of the performance
    part P = J₀ through the FMUs is, up to O(ε²), the Rayleigh quotient of that same Lanczos vector,
    i.e. Lanczos' own value: a consistency check of the FMU wrapping, not an independent estimate
    of μ*(k). Lanczos' value is a lower bound of μ*(k) when it did not converge
    (`mu_star_lanczos.converged` of result.json), and the report says "≥" then.
  * Engine side: the synthesis' trajectories and `faultpid simulate` of the same faults.
  * Every run is scored by `faultpid fmu score` (one implementation of J_μ and the metrics).
"""

import argparse
import json
import pathlib
import subprocess
import sys

import numpy as np
from fmpy.util import read_csv

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import fmu_cosim as master  # noqa: E402

SETS = [("K0", "k0", 0), ("paper", "paper", 1), ("k*", "kstar", 2)]
CHANNELS = [f"phi_{g}[{j}]" for g in "pva" for j in (1, 2, 3)]
GAIN_NAMES = [f"{g}[{j}]" for g in ("KP", "KD", "KI") for j in (1, 2, 3)]
EPS = 0.1  # amplitude of the μ* probe: fault energy ε² = 0.01


def lanczos_state(record):
    """The Lanczos state next to a μ* (`mu_star_lanczos`: {iterations, residual, relative_residual,
    tolerance, converged}); results written before it was an object carry [iterations, residual]
    (convergence not recorded) or nothing (None)."""
    s = record.get("mu_star_lanczos")
    if isinstance(s, dict):
        return s
    if isinstance(s, (list, tuple)) and len(s) == 2:
        return {"iterations": s[0], "residual": s[1], "converged": None}
    return None


def mu_star_text(value, state, spec=".6g"):
    """μ* as the report prints it: the value when Lanczos converged, "≥ value (…)" when it is only
    a lower bound, "value (convergence not recorded)" for an old result."""
    if value is None:
        return "–"
    if state is None or state.get("converged") is None:
        return f"{value:{spec}} (convergence not recorded)"
    if state["converged"]:
        return format(value, spec)
    rel = state.get("relative_residual")
    rel = "" if rel is None else f", relative residual {rel:.1e}"
    return f"≥ {value:{spec}} (Lanczos not converged after {state['iterations']} iterations{rel})"


def gain_start(g):
    return dict(zip(GAIN_NAMES, [*g["kp"], *g["kd"], *g["ki"]]))


def write_faults(path, times, phi):
    np.savetxt(path, np.column_stack([times, phi]), delimiter=",", header=",".join(["time"] + CHANNELS),
               comments="", fmt="%.17g")
    return path


class Case:
    def __init__(self, out, case, faultpid):
        self.name = case
        self.faultpid = faultpid
        self.synth = out / f"synthesis-{case}"
        self.tuned = out / f"tuned-{case}"
        self.untuned = out / "fmu"
        self.work = out / "report" / case
        self.work.mkdir(parents=True, exist_ok=True)
        self.result_path = self.synth / "result.json"
        self.result = json.loads(self.result_path.read_text())
        self.tau = self.result["integrator"]["tau"]
        self.tf = self.result["integrator"]["tf"]
        self.plant_start, pid_params = master.read_parameters(self.tuned / "faultpid_loop.ssv")
        self.pid_params = {k: v for k, v in pid_params.items() if k not in GAIN_NAMES}
        self.phi_star = self.tuned / "phi_star.csv"

    def score(self, csv, faults=None, mu=None, label="run", plots=None, compare=None):
        return master.score(csv, self.result_path, faults=faults, mu=mu, label=label, plots=plots, compare=compare,
                            compare_label="Rust engine")

    def cosim(self, stem, k_index, faults, name):
        """Co-simulate the FMUs with gain set k_index; returns the CSV path."""
        if stem == "kstar":
            pid, start = self.tuned / "faultpid_pid.fmu", dict(self.pid_params)
        else:
            pid = self.untuned / "faultpid_pid.fmu"
            start = {**self.pid_params, **gain_start(self.result["comparison"][k_index]["gains"])}
        run = master.cosimulate(self.untuned / "faultpid_plant.fmu", pid, step=self.tau, stop=self.tf, faults=faults,
                                plant_start=self.plant_start, pid_start=start)
        csv = self.work / f"fmu_{stem}_{name}.csv"
        master.write_csv(run, csv)
        return csv

    def simulate(self, stem, k_index, faults, name):
        """The Rust engine (faultpid simulate, the synthesis' discretisation) under a fault table."""
        g = self.result["comparison"][k_index]["gains"]
        out = self.work / f"engine_{stem}_{name}"
        subprocess.run([self.faultpid, "simulate", "--no-plots", "--config", str(self.synth / "config.toml"),
                        "--kp", ",".join(map(repr, g["kp"])), "--kd", ",".join(map(repr, g["kd"])),
                        "--ki", ",".join(map(repr, g["ki"])), "--fault-csv", str(faults), "--out", str(out)],
                       check=True, capture_output=True, text=True)
        return out / "trajectory.csv"

    def probe_faults(self, stem, sign):
        d = read_csv(self.synth / "directions" / f"{stem}_mu_star.csv")
        phi = np.column_stack([d[c] for c in CHANNELS]) * sign * EPS
        return write_faults(self.work / f"probe_{stem}_{'plus' if sign > 0 else 'minus'}.csv", d["time"], phi)

    def gain_set(self, label, stem, k):
        comparison = self.result["comparison"][k]
        plots = self.work / "plots"
        fmu, engine = {}, {}
        # Nominal.
        csv = self.cosim(stem, k, None, "nominal")
        engine_nominal = self.synth / "trajectories" / f"{stem}_nominal.csv"
        fmu["nominal"] = self.score(csv, label=f"{label} FMU co-simulation, nominal", plots=plots / f"{stem}_nominal",
                                    compare=engine_nominal)
        engine["nominal"] = self.score(engine_nominal)
        # Under φ* (the worst case of k*).
        csv = self.cosim(stem, k, self.phi_star, "worst")
        engine_worst = (self.synth / "trajectories" / "kstar_worst.csv" if stem == "kstar"
                        else self.simulate(stem, k, self.phi_star, "worst"))
        fmu["worst"] = self.score(csv, faults=self.phi_star, label=f"{label} FMU co-simulation, φ* of k*",
                                  plots=plots / f"{stem}_worst", compare=engine_worst)
        engine["worst"] = self.score(engine_worst, faults=self.phi_star)
        # μ*(k): second difference of the performance part along the direction of μ*(k) — the
        # Rayleigh quotient of Lanczos' own vector, so a consistency check of the FMUs (and of the
        # engine's simulate path), not a second estimate of μ*(k).
        mu_star = {"lanczos": comparison["mu_star"], "lanczos_state": lanczos_state(comparison)}
        if (self.synth / "directions" / f"{stem}_mu_star.csv").is_file():
            p0_fmu = fmu["nominal"]["cost"]["J"]
            p0_eng = engine["nominal"]["cost"]["J"]
            p_fmu, p_eng = [], []
            for sign in (1, -1):
                faults = self.probe_faults(stem, sign)
                name = "probe_plus" if sign > 0 else "probe_minus"
                p_fmu.append(self.score(self.cosim(stem, k, faults, name), faults=faults, mu=0)["cost"]["J"])
                p_eng.append(self.score(self.simulate(stem, k, faults, name), faults=faults, mu=0)["cost"]["J"])
            mu_star["fmu"] = (sum(p_fmu) - 2 * p0_fmu) / (2 * EPS ** 2)  # Rayleigh quotient via the FMUs
            mu_star["engine_second_difference"] = (sum(p_eng) - 2 * p0_eng) / (2 * EPS ** 2)
        return {
            "label": label,
            "gains": comparison["gains"],
            "V": comparison["V"],
            "not_certified": comparison["not_certified"],
            "mu_star": mu_star,
            "fmu": fmu,
            "engine": engine,
            "plots": {w: str((plots / f"{stem}_{w}").relative_to(self.work.parent.parent)) for w in ("nominal", "worst")},
        }

    def ssp_check(self):
        """Run the SSP in fmpy.ssp as shipped (no parameter set, no input: the faults FMU plays φ*)
        and compare it with the master's jacobi coupling of the same three FMUs."""
        from fmpy.ssp.simulation import simulate_ssp

        ssp_file = self.tuned / "faultpid_loop.ssp"
        ssp = simulate_ssp(str(ssp_file), stop_time=self.tf, step_size=self.tau)
        plant, pid = self.tuned / "faultpid_plant.fmu", self.tuned / "faultpid_pid.fmu"
        kw = dict(step=self.tau, stop=self.tf, faults_fmu=self.tuned / "faultpid_faults.fmu")
        jacobi = master.cosimulate(plant, pid, coupling="jacobi", **kw)
        feedthrough = master.cosimulate(plant, pid, **kw)
        n = int(round(self.tf / self.tau))
        q = np.column_stack([ssp[f"plant.q[{j}]"][:n] for j in (1, 2, 3)])

        def diff(run):
            return float(np.max(np.abs(q - np.column_stack([run[f"q[{j}]"][1:n + 1] for j in (1, 2, 3)]))))

        return {"rows": len(ssp), "max_abs_q_vs_master_jacobi": diff(jacobi),
                "max_abs_q_vs_master_feedthrough": diff(feedthrough)}

    def run(self):
        with open(self.tuned / "tuning.json") as f:
            tuning = json.load(f)
        sets = [self.gain_set(*s) for s in SETS]
        kstar = sets[2]
        j_fmu = kstar["fmu"]["worst"]["cost"]["J"]
        return {
            "case": self.name,
            "status": self.result["status"],
            "message": self.result["message"],
            "mu": self.result["mu"],
            "mu_min": self.result["mu_min"],
            "gamma": self.result["gamma"],
            "gains_on_bounds": self.result["gains_on_bounds"],
            "J_star": self.result["J_star"],
            "J_star_fmu": j_fmu,
            "J_star_relative_gap": (j_fmu - self.result["J_star"]) / abs(self.result["J_star"]),
            "method": self.result["integrator"]["method"],
            "tuned_fmu": {"path": str(self.tuned / "faultpid_pid.fmu"), "guid": tuning["guid"],
                          "untuned_guid": tuning["untuned_guid"]},
            "ssp": self.ssp_check(),
            "gain_sets": sets,
        }


def fmt(x, spec=".4g"):
    return "–" if x is None else format(x, spec)


def triple(v, spec=".4g"):
    return ", ".join(fmt(x, spec) for x in v)


def settling(v):
    return ", ".join("no" if s is None else f"{s:.3f}" for s in v)


def case_markdown(c, out):
    lines = [f"## Case `{c['case']}`", ""]
    if c["status"] == "attained":
        lines.append(f"**Bound attained**: μ_min = {c['mu_min']:.6f} (γ = {c['gamma']:.6f}); k* is certified at that μ.")
    else:
        hits = ", ".join(f"{h['gain']} ({h['bound']})" for h in c["gains_on_bounds"]) or "none"
        lines.append(f"**No finite μ_min was attained** (status `{c['status']}`): the bisection reached its floor "
                     f"μ = {c['mu']:.6g} still feasible, so the criterion keeps rewarding weaker control; k* is the "
                     f"solution at that floor, with gains on the box: {hits}. The tuned FMU carries these gains "
                     f"anyway and records the status in `resources/tuning.json`. Use the `engineering` case.")
    lines += ["",
              f"Tuned PID FMU `{c['tuned_fmu']['path']}`: GUID `{c['tuned_fmu']['guid']}` "
              f"(untuned `{c['tuned_fmu']['untuned_guid']}`).", "",
              f"J_μ(k*, φ*) at μ = {c['mu']:.6g}: synthesis {c['J_star']:.6f}, FMU co-simulation {c['J_star_fmu']:.6f} "
              f"(relative {c['J_star_relative_gap']:+.2e}; game discretisation `{c['method']}`"
              + ("" if c["method"] == "sampled" else ", which the co-simulation does not reproduce") + ").", "",
              f"SSP (`faultpid_loop.ssp` in `fmpy.ssp.simulate_ssp` as shipped: no parameter set, no input; its faults FMU plays φ*): max |Δq| against the master with "
              f"the same one-step-delay coupling {c['ssp']['max_abs_q_vs_master_jacobi']:.1e}, against the "
              f"feedthrough master {c['ssp']['max_abs_q_vs_master_feedthrough']:.1e}.", ""]
    head = "| quantity | " + " | ".join(f"{s['label']} FMU | {s['label']} engine" for s in c["gain_sets"]) + " |"
    lines += [head, "|---|" + "---|" * (2 * len(c["gain_sets"]))]

    def row(name, fmu, engine):
        cells = []
        for s in c["gain_sets"]:
            cells += [fmu(s), engine(s)]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")

    def same(f):
        return f, f

    for key, name in (("kp", "KP"), ("kd", "KD"), ("ki", "KI")):
        row(name, *same(lambda s, key=key: triple(s["gains"][key])))
    row("V_μ(k) = max_φ J_μ(k, φ)", lambda s: "", lambda s: "not concave (V = ∞)" if s["V"] is None else f"{s['V']:.6f}")
    row("worst-case J: J_μ(k, φ*) [φ* of k*]", lambda s: f"{s['fmu']['worst']['cost']['J']:.6f}",
        lambda s: f"{s['engine']['worst']['cost']['J']:.6f}")
    row("μ*(k) (FMU: Rayleigh quotient of the Lanczos direction; engine: Lanczos)",
        lambda s: fmt(s["mu_star"].get("fmu"), ".6g"),
        lambda s: mu_star_text(s["mu_star"]["lanczos"], s["mu_star"].get("lanczos_state")))
    row("J(k, 0)", lambda s: f"{s['fmu']['nominal']['cost']['J']:.6f}",
        lambda s: f"{s['engine']['nominal']['cost']['J']:.6f}")
    for which, title in (("nominal", "nominal"), ("worst", "under φ*")):
        row(f"{title} 2 % settling [s]", lambda s, w=which: settling(s["fmu"][w]["performance"]["settling_time_2pct"]),
            lambda s, w=which: settling(s["engine"][w]["performance"]["settling_time_2pct"]))
        row(f"{title} final error", lambda s, w=which: triple(s["fmu"][w]["performance"]["final_error"], ".2e"),
            lambda s, w=which: triple(s["engine"][w]["performance"]["final_error"], ".2e"))
        row(f"{title} peak torque", lambda s, w=which: triple(s["fmu"][w]["performance"]["peak_torque"], ".2f"),
            lambda s, w=which: triple(s["engine"][w]["performance"]["peak_torque"], ".2f"))
    lines.append("")
    lines.append("Plots (FMU co-simulation solid, Rust engine dashed):")
    lines.append("")
    for s in c["gain_sets"]:
        for which, title in (("nominal", "nominal"), ("worst", "under φ* of k*")):
            d = s["plots"][which]
            lines.append(f"* {s['label']}, {title}: [positions]({d}/positions.png), [errors]({d}/errors.png), "
                         f"[torques]({d}/torques.png)")
    kd = s["plots"]["worst"]
    lines += ["", f"![k* under φ*: positioning errors]({kd}/errors.png)", "",
              f"The worst-case faults φ* themselves: `synthesis-{c['case']}/plots/kstar_worst/faults.png`.", ""]
    return "\n".join(lines)


def markdown(report, out):
    lines = [
        "# faultpid: tuned FMUs and the evidence", "",
        "Generated by `scripts/main-job.sh` (`scripts/report.py`). For each built-in case: the min–max synthesis "
        "(`faultpid synthesize`), its gains k* written into the PID FMU (`--fmu-out`), and K0, the paper's gains "
        "and k* side by side. Every figure twice: **FMU** = the plant and PID FMUs co-simulated through fmpy "
        "(`scripts/fmu_cosim.py`, direct feedthrough, communication step H = τ = 1 ms; K0 and the paper's gains as "
        "start values of the untuned PID FMU, k* as the tuned FMU's own defaults); **engine** = the Rust closed loop in "
        "the synthesis' discretisation (`sampled`: the PID's command held over each step, the plant by RK4). All scored by `faultpid fmu score`.", "",
        "* *worst-case J* is J_μ(k, φ*) with φ* the certified worst case of k* at the case's μ. For k* it is "
        "V_μ(k*); for K0 and the paper's gains the inner maximum is not concave at that μ (V_μ = ∞), so this is "
        "only how they fare under k*'s worst case.",
        "* *μ\\*(k)*: engine = Lanczos on the exact Hessian (\"≥\": Lanczos stopped at its iteration cap "
        "before its residual tolerance, so the value is a lower bound of μ\\*(k) — the largest Ritz value never "
        "exceeds λ_max); FMU = the second difference of J₀ through the FMUs along the Lanczos direction d, "
        f"(J₀(εd) + J₀(−εd) − 2J₀(0))/(2ε²), ε = {EPS} (fault energy ε²). That is, up to O(ε²), the Rayleigh "
        "quotient of Lanczos' own vector — Lanczos' value again, computed through the FMUs: a consistency check "
        "of the FMU wrapping, not an independent estimate of μ\\*(k).",
        "* settling: last entry into the ±2 % band of each joint's step (\"no\": outside at t_f).", "",
    ]
    for c in report["cases"]:
        lines.append(case_markdown(c, out))
    lines += spec_ab4_markdown(out)
    lines += robots_markdown(report.get("robots", []))
    return "\n".join(lines) + "\n"


def spec_ab4_markdown(out):
    """The paper case as the method discretises it (AB4), when the main job solved it: for the record,
    without FMUs (no co-simulation reproduces an AB4 game: its start-up evaluates the controller
    inside the first steps)."""
    path = out / "synthesis-paper-ab4" / "result.json"
    if not path.exists():
        return []
    r = json.loads(path.read_text())
    g = r["gains"]
    mu_min = "none (bound not attained)" if r["mu_min"] is None else f"{r['mu_min']:.6f}"
    return ["## The paper case under the method's AB4 (for the record, no FMUs)", "",
            f"`synthesis-paper-ab4/`: status `{r['status']}`, μ_min {mu_min}, reported μ = {r['mu']:.6g}, "
            f"J_μ(k*, φ*) = {r['J_star']:.6f}, μ*(k*): {mu_star_text(r['mu_star'], lanczos_state(r))}; "
            f"k*: KP {fmt_list(g['kp'])}, "
            f"KD {fmt_list(g['kd'])}, KI {fmt_list(g['ki'])}. The FMUs above are tuned with the sampled-data game "
            "instead, whose J the co-simulation reproduces.", ""]


def robot_rows(out):
    """The example robots of `examples/` as the main job ran them: `robot-<name>/` (simulate with the
    robot's K0, nominal) and, for those synthesised, `synthesis-<name>/` + `tuned-<name>/` (the tuned
    FMUs co-simulated here under φ* and nominally, J scored by `faultpid fmu score`)."""
    rows = []
    for sim in sorted(out.glob("robot-*/summary.json")):
        name = sim.parent.name.removeprefix("robot-")
        s = json.loads(sim.read_text())
        row = {"robot": name, "joints": len(s["final_error"]), "J_K0_nominal": s["J"],
               "settling_K0": s["settling_time_2pct"], "limit_violations_K0": len(s.get("limit_violations", []))}
        result = out / f"synthesis-{name}" / "result.json"
        tuned = out / f"tuned-{name}"
        if result.exists() and (tuned / "faultpid_pid.fmu").exists():
            r = json.loads(result.read_text())
            plant_start, pid_start = master.read_parameters(tuned / "faultpid_loop.ssv")
            integ = r["integrator"]
            scores = {}
            for label, faults in (("nominal", None), ("worst", tuned / "phi_star.csv")):
                run = master.cosimulate(tuned / "faultpid_plant.fmu", tuned / "faultpid_pid.fmu", step=integ["tau"],
                                        stop=integ["tf"], faults=faults, plant_start=plant_start,
                                        pid_start=pid_start)
                csv = tuned / f"cosim-{label}.csv"
                master.write_csv(run, csv)
                scores[label] = master.score(csv, result, faults=faults, label=label)
            row.update({
                "status": r["status"], "mu_min": r["mu_min"], "J_star": r["J_star"],
                "J_star_fmu": scores["worst"]["cost"]["J"],
                "J_star_relative_gap": (scores["worst"]["cost"]["J"] - r["J_star"]) / abs(r["J_star"]),
                "gains": r["gains"], "synthesis_seconds": r["timings"]["total"],
                "settling_kstar_nominal_fmu": scores["nominal"]["performance"]["settling_time_2pct"],
                "settling_kstar_worst_fmu": scores["worst"]["performance"]["settling_time_2pct"],
            })
        rows.append(row)
    return rows


def robots_markdown(rows):
    if not rows:
        return []
    lines = ["## Example robots (`examples/*.toml`)", "",
             "Each URDF example simulated with its default gains K0 (`robot-<name>/`), and the synthesis where "
             "the main job runs it (`synthesis-<name>/`, tuned FMUs in `tuned-<name>/`, co-simulated through "
             "fmpy at H = τ with the bundle's parameter set).", "",
             "| robot | joints | J(K0, 0) | settling K0 [s] | limits violated (K0) | synthesis | μ_min | J* engine | "
             "J* FMU (gap) | settling k* nominal / φ* (FMU) [s] | time [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "status" in r:
            syn = [r["status"], fmt(r["mu_min"], ".6f"), f"{r['J_star']:.6f}",
                   f"{r['J_star_fmu']:.6f} ({r['J_star_relative_gap']:+.1e})",
                   f"{settling(r['settling_kstar_nominal_fmu'])} / {settling(r['settling_kstar_worst_fmu'])}",
                   f"{r['synthesis_seconds']:.0f}"]
        else:
            syn = ["not run (time)", "-", "-", "-", "-", "-"]
        lines.append("| " + " | ".join([r["robot"], str(r["joints"]), f"{r['J_K0_nominal']:.6f}",
                                        settling(r["settling_K0"]), str(r["limit_violations_K0"])] + syn) + " |")
    return lines + [""]


def fmt_list(v):
    return "(" + ", ".join(f"{x:.4g}" for x in v) + ")"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="out/main", help="the main job's output directory")
    parser.add_argument("--cases", nargs="+", default=["paper", "engineering"])
    args = parser.parse_args(argv)
    out = pathlib.Path(args.out)
    faultpid = master.faultpid_binary()
    report = {"cases": [Case(out, case, faultpid).run() for case in args.cases], "robots": robot_rows(out)}
    (out / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    (out / "report.md").write_text(markdown(report, out))
    for c in report["cases"]:
        k = c["gain_sets"][2]
        print(f"{c['case']}: status {c['status']}, mu {c['mu']:.6g}; J_mu(k*, phi*) synthesis {c['J_star']:.6f}, "
              f"FMU {c['J_star_fmu']:.6f} ({c['J_star_relative_gap']:+.2e}); mu*(k*) Lanczos "
              f"{mu_star_text(k['mu_star']['lanczos'], k['mu_star'].get('lanczos_state'))}, FMU (Rayleigh quotient, "
              f"consistency check) {fmt(k['mu_star'].get('fmu'), '.6g')}; nominal settling FMU "
              f"[{settling(k['fmu']['nominal']['performance']['settling_time_2pct'])}]")
    for r in report["robots"]:
        extra = ""
        if "status" in r:
            extra = (f"; synthesis {r['status']}, mu_min {fmt(r['mu_min'], '.6f')}, J* {r['J_star']:.6f}, "
                     f"FMU {r['J_star_fmu']:.6f} ({r['J_star_relative_gap']:+.2e})")
        print(f"robot {r['robot']} ({r['joints']} joints): J(K0, 0) {r['J_K0_nominal']:.6f}{extra}")
    print(f"wrote {out / 'report.md'} and {out / 'report.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
