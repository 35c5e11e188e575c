#!/usr/bin/env bash
# The whole test suite: formatting, lints, the API docs, the Rust tests, then the Python (fmpy)
# tests.
# Prepares everything it needs itself (the Python venv; the release binary and the two FMUs that
# the Rust importer tests and the pytest tests load, built once into target/fmu-test).
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*" >&2; }

step "Python environment (.venv)"
scripts/setup-python.sh

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy (warnings are errors, whole workspace)"
cargo clippy --locked --release --workspace --all-targets -- -D warnings

step "cargo doc (warnings are errors, whole workspace)"
RUSTDOCFLAGS="-D warnings" cargo doc --locked --release --no-deps --workspace

step "build faultpid and package the FMUs (faultpid fmu build)"
cargo build --locked --release
export FAULTPID_FMU_DIR=$PWD/target/fmu-test
target/release/faultpid fmu build --out "$FAULTPID_FMU_DIR"
# The same two .so files packaged for the 6-DOF UR5-class example robot (tests/python/test_fmu_robots.py).
if [[ -f examples/ur5like.toml ]]; then
  export FAULTPID_FMU_DIR_UR5LIKE=$PWD/target/fmu-test-ur5like
  target/release/faultpid fmu build --config examples/ur5like.toml --out "$FAULTPID_FMU_DIR_UR5LIKE"
fi

step "cargo test (release, whole workspace)"
cargo test --locked --release --workspace

step "pytest tests/python"
export FAULTPID_BIN=${FAULTPID_BIN:-$PWD/target/release/faultpid}
# Every exit status but 0 fails, including 5 (no tests collected: the suite went missing).
exec .venv/bin/python -m pytest tests/python -q
