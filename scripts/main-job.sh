#!/usr/bin/env bash
# The main job, end to end on a fresh checkout (the README's first command):
#  1. builds faultpid and simulates the paper's robot with its initial gains K0, nominally and under
#     six sensor-fault scenarios (out/main/<run>/);
#  2. builds the two FMI 2.0 FMUs, robot plant and fault-aware PID (out/main/fmu/);
#  3. runs the min–max synthesis on both built-in cases, paper and engineering, as the sampled-data
#     game the FMUs run (out/main/synthesis-<case>/; the paper case also under the method's AB4,
#     out/main/synthesis-paper-ab4/), and writes each k* into a tuned PID FMU with the SSP and the
#     worst-case faults φ* (out/main/tuned-<case>/);
#  4. simulates every example robot of examples/ with its default gains and synthesises the 2-link
#     arm (out/main/robot-<name>/, synthesis-planar2/, tuned-planar2/);
#  5. co-simulates the FMUs through fmpy (nominal, under φ*, μ* probes) for K0, the paper's gains and
#     k*, scores every run against the Rust engine, and writes out/main/report.md (with plots) and
#     out/main/report.json.
# The Python environment (.venv: pinned fmpy, numpy) is created by scripts/setup-python.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo build --locked --release --quiet
faultpid=${CARGO_TARGET_DIR:-target}/release/faultpid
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

echo "== fmu"
"$faultpid" fmu build --out "$out/fmu"

# The min–max synthesis on both built-in cases (docs/method.md), k* into the bundle's FMUs. The game is the
# sampled-data loop the FMUs run (`--method sampled`; the engineering case's default), so the
# co-simulation reproduces J*; the paper case is also solved as the method discretises it (AB4), for the
# record (no FMUs: no co-simulation reproduces an AB4 game).
echo "== synthesis: paper case, AB4 (the method's discretisation)"
"$faultpid" synthesize --case paper --out "$out/synthesis-paper-ab4"
for case in paper engineering; do
  echo "== synthesis: $case case, sampled-data game"
  "$faultpid" synthesize --case "$case" --method sampled --out "$out/synthesis-$case" \
    --fmu-out "$out/tuned-$case" --fmu-from "$out/fmu"
done

# The example robots of examples/ (URDF files the project writes, docs/your-own-robot.md): each
# simulated with its default gains K0; the 2-link arm also synthesised, tuned FMUs and all (the
# 6-DOF synthesis does not fit the main job's time yet: see docs/benchmarks.md).
for config in examples/*.toml; do
  name=$(basename "$config" .toml)
  echo "== robot $name: faultpid robot, simulate with K0"
  "$faultpid" robot --config "$config" --json > /dev/null
  "$faultpid" simulate --config "$config" --no-plots --out "$out/robot-$name"
done
echo "== synthesis: examples/planar2.toml (2-link arm), tuned FMUs"
"$faultpid" fmu build --config examples/planar2.toml --out "$out/fmu-planar2"
"$faultpid" synthesize --config examples/planar2.toml --out "$out/synthesis-planar2" \
  --fmu-out "$out/tuned-planar2" --fmu-from "$out/fmu-planar2"
echo "== synthesis: examples/ur5like.toml (6-joint arm, sampled game, N = 2000), tuned FMUs"
"$faultpid" fmu build --config examples/ur5like.toml --out "$out/fmu-ur5like"
"$faultpid" synthesize --config examples/ur5like.toml --out "$out/synthesis-ur5like" \
  --fmu-out "$out/tuned-ur5like" --fmu-from "$out/fmu-ur5like"

echo "== report: co-simulation of the FMUs against the Rust engine"
scripts/setup-python.sh
FAULTPID_BIN=$faultpid .venv/bin/python scripts/report.py --out "$out"
echo
echo "main job done: results in $out/, report $out/report.md"
