#!/usr/bin/env bash
# The whole test suite: formatting, lints, the Rust tests, then the Python (fmpy) tests.
# Prepares everything it needs itself (the Python venv; the release binary the pytest tests drive).
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*" >&2; }

step "Python environment (.venv)"
scripts/setup-python.sh

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy (warnings are errors)"
cargo clippy --locked --release --all-targets -- -D warnings

step "cargo test (release)"
cargo test --locked --release

step "pytest tests/python"
export FAULTPID_BIN=${FAULTPID_BIN:-$PWD/target/release/faultpid}
set +e
.venv/bin/python -m pytest tests/python -q
rc=$?
set -e
if [[ $rc -eq 5 ]]; then
  echo "pytest collected no tests (exit 5): nothing to run in tests/python, not a failure" >&2
  rc=0
fi
exit $rc
