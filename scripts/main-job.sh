#!/usr/bin/env bash
# The main job on the built-in case (the paper's cylindrical robot, initial gains K0):
# builds faultpid, simulates the nominal run and a set of sensor-fault scenarios, then runs the
# min–max synthesis on both built-in cases (paper, engineering) and builds the two FMI 2.0 FMUs
# (robot plant, fault-aware PID), followed by a plant + PID co-simulation of them through fmpy
# when the project's Python environment (.venv, scripts/setup-python.sh) exists.
# Results (trajectory CSV, summary JSON, plots) go to out/main/<run>/, the FMUs to out/main/fmu/.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo build --locked --release --quiet
faultpid=target/release/faultpid
out=${1:-out/main}

run() {
  local name=$1; shift
  echo "== $name"
  "$faultpid" simulate --out "$out/$name" "$@"
}

run nominal
run position-bias --fault bias:channel=p1,value=0.05,onset=0.5
run velocity-drift --fault drift:channel=v2,rate=0.2,onset=0.3
run position-gain-drop --fault gain-drop:channel=p3,rho=0.5,onset=0.5
run position-dropout --fault dropout:channel=p1,mode=freeze,start=0.4,duration=0.1,period=0.5,count=3
run sensor-noise --fault noise:channel=p1,sigma=0.005,cutoff=20,seed=1 \
  --fault noise:channel=v1,sigma=0.05,cutoff=20,seed=2

# The min–max synthesis on both built-in cases (SPEC §4–8).
echo "== synthesis: paper case"
"$faultpid" synthesize --case paper --out "$out/synthesis-paper"
echo "== synthesis: engineering case"
"$faultpid" synthesize --case engineering --out "$out/synthesis-engineering"
echo "== fmu"
"$faultpid" fmu build --out "$out/fmu"
if [[ -x .venv/bin/python ]]; then
  .venv/bin/python scripts/fmu_cosim.py --plant "$out/fmu/faultpid_plant.fmu" --pid "$out/fmu/faultpid_pid.fmu" \
    --out "$out/fmu/cosim.csv"
fi
echo
echo "main job done: results in $out/"
