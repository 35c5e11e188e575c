#!/usr/bin/env python3
"""A small fmpy co-simulation master: the robot plant FMU and the fault-aware PID FMU in a loop,
optionally with fault signals from an fmpy input CSV (columns time, phi_p[1], ..., phi_a[n]) —
e.g. the worst-case faults phi_star.csv of `faultpid synthesize`. The joint count n is read from
the plant's model description (its inputs u[1..n]), so the FMUs of any robot
(`faultpid fmu build --config F`) run unchanged.

Coupling scheme `feedthrough` (the default), at every communication point t_k = k*H (k = 0..K):
  1. apply the fault signals phi(t_k) to the plant (fmpy's Input, value after a step);
  2. read the plant's sensor readings q_meas, qdot_meas and set them as the PID's inputs;
  3. read the PID's u (direct feedthrough: it already reflects those inputs) and set it as the
     plant's input; record the row;
  4. fmi2DoStep both FMUs from t_k by H (inputs held over the step).
`faultpid fmu reference --scheme cosim` computes the same scheme with the core library.

Coupling scheme `jacobi`: what `fmpy.ssp.simulate_ssp` does with an SSP of the same FMUs — every
connector starts at 0; each step first sets every FMU's inputs from the connector values, steps all
FMUs, then copies outputs to the connected inputs and the system inputs (faults, sampled at t_k) to
the plant. Every signal therefore arrives one step late (u = 0 and phi = 0 on the first step). The
rows are the values at t_k that drive the step from t_k (the readings the PID steps with, the u and
phi the plant steps with), as here; fmpy.ssp records them at t_{k-1}. `faultpid simulate --method
sampled-delay` computes this loop with the core library.

Usage (command line):
  scripts/fmu_cosim.py --plant faultpid_plant.fmu --pid faultpid_pid.fmu \
      [--faults-fmu faultpid_faults.fmu | --faults phi_star.csv] [--parameters faultpid_loop.ssv] \
      [--step 1e-3] [--stop 2] [--set FMU.NAME=VALUE ...] [--coupling feedthrough|jacobi] [--out result.csv]
`--faults-fmu` adds the bundle's faults FMU as a third slave (its phi_* outputs drive the plant's
inputs; `--set faults.table=0` switches its table off).
`--score result.json` scores the run with `faultpid fmu score` (J_mu, final error, settling, peak
torque, the one implementation of the objective the synthesis uses) against the case of that result.
`--parameters` applies an SSP parameter set (`plant.NAME`, `pid.NAME`, as `faultpid synthesize
--fmu-out` writes it); `--set plant.m3=1.2` or `--set pid.KP[1]=150` sets single start values
(applied after it). All are set before initialization.
From Python: `cosimulate(plant, pid, step=..., stop=..., faults=..., plant_start=..., pid_start=...,
coupling=...)`, `read_parameters(ssv)`, `write_csv(result, path)`, `score(csv, result_json, faults)`.
"""

import argparse
import contextlib
import io
import json
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.simulation import Input
from fmpy.util import read_csv

def names(prefix, n=3):
    """`prefix[1]` … `prefix[n]`, as the FMUs name their per-joint variables."""
    return [f"{prefix}[{j}]" for j in range(1, n + 1)]


class Component:
    """One co-simulation FMU: model description, instance and value references by name."""

    def __init__(self, filename, instance_name, logger=None):
        self.md = read_model_description(filename)
        self.dir = extract(filename)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.type = {v.name: v.type for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.fmu.instantiate()
        self.joints = sum(1 for v in self.md.modelVariables if v.name.startswith("u["))

    def refs(self, variable_names):
        missing = [n for n in variable_names if n not in self.vr]
        if missing:
            raise KeyError(f"{self.md.modelName}: unknown variables {missing}")
        return [self.vr[n] for n in variable_names]

    def get(self, variable_names):
        return self.fmu.getReal(self.refs(variable_names))

    def set(self, variable_names, values):
        """Set Real variables by setReal and Integer ones (e.g. the plant's `integrator`) by setInteger."""
        pairs = list(zip(variable_names, values))
        self.refs([n for n, _ in pairs])  # unknown names first, all at once
        reals = [(n, v) for n, v in pairs if self.type[n] != "Integer"]
        integers = [(n, v) for n, v in pairs if self.type[n] == "Integer"]
        if reals:
            self.fmu.setReal(self.refs([n for n, _ in reals]), [float(v) for _, v in reals])
        if integers:
            if any(int(v) != v for _, v in integers):
                raise ValueError(f"{self.md.modelName}: non-integer value for {[n for n, _ in integers]}")
            self.fmu.setInteger(self.refs([n for n, _ in integers]), [int(v) for _, v in integers])

    def close(self):
        """Terminate (when the instance still allows it) and free the instance."""
        try:
            self.fmu.terminate()
        except Exception:  # noqa: BLE001 — after an fmi2Error only freeing is allowed; the error is already raised
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def columns(n=3):
    """The columns of a co-simulation result for n joints."""
    return (["time"] + names("q", n) + names("qdot", n) + names("q_meas", n) + names("qdot_meas", n)
            + names("u", n) + names("ups", n))


COLUMNS = columns()


COUPLINGS = ("feedthrough", "jacobi")


def read_parameters(ssv, skip=()):
    """Start values of an SSP parameter set (.ssv) as (plant_start, pid_start) dicts; parameters
    whose name (without the component prefix) is in `skip` are left out."""
    from fmpy.ssp.ssd import read_ssv

    plant, pid = {}, {}
    for p in read_ssv(str(ssv)).parameters:
        component, _, name = p.name.partition(".")
        if component not in ("plant", "pid"):
            raise ValueError(f"{ssv}: parameter {p.name} is for neither plant nor pid")
        if p.type not in ("Real", "Integer"):
            raise ValueError(f"{ssv}: parameter {p.name} is {p.type}, expected Real or Integer")
        if name not in skip:
            value = float(p.value) if p.type == "Real" else int(p.value)
            (plant if component == "plant" else pid)[name] = value
    return plant, pid


FAULT_GROUPS = ("phi_p", "phi_v", "phi_a")


def fault_names(n):
    """The fault signals of n joints: phi_p[1..n], phi_v[1..n], phi_a[1..n]."""
    return [name for g in FAULT_GROUPS for name in names(g, n)]


def cosimulate(plant_fmu, pid_fmu, step=1e-3, stop=2.0, faults=None, plant_start=None, pid_start=None,
               coupling="feedthrough", faults_fmu=None, faults_start=None):
    """Run the coupled simulation; returns a numpy structured array with `columns(n)`.

    With `faults_fmu` (a faultpid_faults.fmu) the fault signals come from that FMU instead of the
    `faults` CSV: it is a third co-simulation slave whose outputs phi_* feed the plant's inputs, and
    the result gets the columns phi_*[j] it played."""
    if coupling not in COUPLINGS:
        raise ValueError(f"coupling {coupling!r}: expected one of {COUPLINGS}")
    steps = int(round(stop / step))
    if steps < 1 or abs(steps * step - stop) > 1e-9 * stop:
        raise ValueError(f"stop time {stop} is not a multiple of the step {step}")
    if faults and faults_fmu:
        raise ValueError("give the fault signals as a CSV or as a faults FMU, not both")
    plant = Component(plant_fmu, "plant")
    pid = Component(pid_fmu, "pid")
    source = Component(faults_fmu, "faults") if faults_fmu else None
    n = plant.joints
    try:
        if pid.joints != n:
            raise ValueError(f"{plant_fmu} has {n} joints, {pid_fmu} has {pid.joints}")
        slaves = [(plant, plant_start or {}), (pid, pid_start or {})]
        if source:
            slaves.append((source, faults_start or {}))
        for c, start in slaves:
            c.fmu.setupExperiment(startTime=0.0, stopTime=stop)
            if start:
                c.set(list(start), list(start.values()))
            c.fmu.enterInitializationMode()
            c.fmu.exitInitializationMode()
        signals = read_csv(faults) if faults else None
        # fmpy warns about every plant input the file lacks; u comes from the PID, so only the
        # other warnings are passed on.
        with contextlib.redirect_stdout(io.StringIO()) as said:
            fault_input = Input(plant.fmu, plant.md, signals)
        for line in said.getvalue().splitlines():
            if not line.startswith('Warning: missing input for variable "u['):
                print(line)
        if coupling == "jacobi":
            return _jacobi(plant, pid, step, steps, fault_input, n, source)
        rows = []
        readings_names = names("q_meas", n) + names("qdot_meas", n)
        phi_names = fault_names(n)
        for k in range(steps + 1):
            t = k * step
            fault_input.apply(t, continuous=True, discrete=True, after_event=True)
            phi = []
            if source:
                phi = source.get(phi_names)
                plant.set(phi_names, phi)
            readings = plant.get(readings_names)
            pid.set(readings_names, readings)
            u = pid.get(names("u", n))
            plant.set(names("u", n), u)
            rows.append([t] + plant.get(names("q", n) + names("qdot", n)) + readings + u + pid.get(names("ups", n))
                        + phi)
            if k == steps:
                break
            h = (k + 1) * step - t
            for c in (plant, pid, source):
                if c:
                    c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    finally:
        for c in (plant, pid, source):
            if c:
                c.close()
    cols = columns(n) + (fault_names(n) if source else [])
    return np.array([tuple(r) for r in rows], dtype=[(c, np.float64) for c in cols])


def _jacobi(plant, pid, step, steps, fault_input, n, source=None):
    """fmpy.ssp's scheme (see the module docs): inputs from the previous exchange, then step all.
    With a faults FMU (`source`), its outputs after each step reach the plant at the next one."""
    readings = names("q_meas", n) + names("qdot_meas", n)
    faults = fault_names(n)
    u, pid_in = [0.0] * n, [0.0] * (2 * n)
    plant_faults = [0.0] * (3 * n)
    plant.set(names("u", n), u)
    plant.set(faults, plant_faults)
    # Row k holds what the plant is driven with over the step from t_k: on the first step the
    # connections' start value (u = 0), not the PID's output, which reaches the plant a step later.
    rows = [[0.0] + plant.get(names("q", n) + names("qdot", n)) + pid_in + u
            + pid.get(names("ups", n)) + (plant_faults if source else [])]
    for k in range(steps):
        t = k * step
        plant.set(names("u", n), u)
        plant.set(faults, plant_faults)
        pid.set(readings, pid_in)
        h = (k + 1) * step - t
        for c in (plant, pid, source):
            if c:
                c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        pid_in = plant.get(readings)
        u = pid.get(names("u", n))
        if source:
            plant_faults = source.get(faults)
        else:
            # The system inputs sampled at t_k reach the plant's connectors after the step.
            fault_input.apply(t, continuous=True, discrete=True, after_event=True)
            plant_faults = plant.get(faults)
        rows.append([(k + 1) * step] + plant.get(names("q", n) + names("qdot", n)) + pid_in + u
                    + pid.get(names("ups", n)) + (plant_faults if source else []))
    cols = columns(n) + (fault_names(n) if source else [])
    return np.array([tuple(r) for r in rows], dtype=[(c, np.float64) for c in cols])


def write_faults_csv(result, path):
    """The phi_* columns of a run with a faults FMU as an fmpy input CSV (what `score` reads)."""
    n = sum(1 for c in result.dtype.names if c.startswith("u["))
    cols = ["time"] + fault_names(n)
    header = ",".join(cols)
    np.savetxt(path, np.column_stack([result[c] for c in cols]), delimiter=",", header=header, comments="",
               fmt="%.17g")


ROOT = pathlib.Path(__file__).resolve().parents[1]


def faultpid_binary():
    """The faultpid command: $FAULTPID_BIN, else the workspace's release build."""
    return os.environ.get("FAULTPID_BIN", str(ROOT / "target" / "release" / "faultpid"))


def write_csv(result, path):
    """Write a co-simulation result (structured array) as CSV, exactly (17 significant digits)."""
    header = ",".join(f'"{c}"' for c in result.dtype.names)
    np.savetxt(path, np.array(result.tolist()), delimiter=",", header=header, comments="", fmt="%.17g")


def score(csv, result_json, faults=None, mu=None, label="run", plots=None, compare=None, compare_label=None):
    """`faultpid fmu score` of a run CSV against the case of a synthesis result: a dict with
    `cost` (J and its terms) and `performance` (final error, settling, peak torque)."""
    cmd = [faultpid_binary(), "fmu", "score", "--result", str(result_json), "--csv", str(csv), "--label", label]
    if faults is not None:
        cmd += ["--faults", str(faults)]
    if mu is not None:
        cmd += ["--mu", repr(float(mu))]
    if plots is not None:
        cmd += ["--plots", str(plots)]
        if compare is not None:
            cmd += ["--compare", str(compare), "--compare-label", compare_label or "compare"]
    done = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(done.stdout)


def parse_start(items):
    """`--set` items as start values per FMU: (plant, pid, faults) dicts."""
    starts = {"plant": {}, "pid": {}, "faults": {}}
    for item in items:
        target, _, assignment = item.partition(".")
        name, eq, value = assignment.partition("=")
        if target not in starts or not eq:
            raise SystemExit(f"--set {item}: expected plant.NAME=VALUE, pid.NAME=VALUE or faults.NAME=VALUE")
        starts[target][name] = float(value)
    return starts["plant"], starts["pid"], starts["faults"]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--plant", required=True)
    parser.add_argument("--pid", required=True)
    parser.add_argument("--faults", help="fmpy input CSV with phi_* columns")
    parser.add_argument("--faults-fmu", help="a faultpid_faults.fmu whose outputs phi_* drive the plant instead")
    parser.add_argument("--parameters", help="SSP parameter set (.ssv) with plant.NAME / pid.NAME start values")
    parser.add_argument("--coupling", choices=COUPLINGS, default="feedthrough")
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--stop", type=float, default=2.0)
    parser.add_argument("--set", action="append", default=[], metavar="FMU.NAME=VALUE")
    parser.add_argument("--out", help="result CSV (default: print the final row)")
    parser.add_argument("--score", metavar="RESULT.json", help="score the run against this synthesis result")
    args = parser.parse_args(argv)
    plant_start, pid_start = read_parameters(args.parameters) if args.parameters else ({}, {})
    extra_plant, extra_pid, faults_start = parse_start(args.set)
    plant_start.update(extra_plant)
    pid_start.update(extra_pid)
    result = cosimulate(args.plant, args.pid, args.step, args.stop, args.faults, plant_start, pid_start,
                        coupling=args.coupling, faults_fmu=args.faults_fmu, faults_start=faults_start)
    if args.out:
        write_csv(result, args.out)
        print(f"wrote {args.out} ({len(result)} rows)")
    last = result[-1]
    joints = sum(1 for c in result.dtype.names if c.startswith("u["))
    print("t = %g: q = [%s], u = [%s]" % (
        last["time"],
        ", ".join(f"{last[c]:.6f}" for c in names("q", joints)),
        ", ".join(f"{last[c]:.4f}" for c in names("u", joints)),
    ))
    if args.score:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            csv = args.out or os.path.join(tmp, "run.csv")
            if not args.out:
                write_csv(result, csv)
            faults = args.faults
            if args.faults_fmu:
                faults = os.path.join(tmp, "phi.csv")
                write_faults_csv(result, faults)
            s = score(csv, args.score, faults=faults)
        c, p = s["cost"], s["performance"]
        print(f"J_mu = {c['J']:.9g} (mu {c['mu']:g}: state {c['state']:.6g}, control {c['control']:.6g}, "
              f"fault energy {c['fault_energy']:.6g}); final error {p['final_error']}, "
              f"settling 2 % {p['settling_time_2pct']}, peak torque {p['peak_torque']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
