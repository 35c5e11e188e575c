#!/usr/bin/env bash
# Regenerate the committed model descriptions (modelDescription/<modelIdentifier>.xml) from the
# FMU crates' variable tables. A test (fmu/*/tests/model.rs) fails while they differ.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for fmu in faultpid_plant faultpid_pid faultpid_faults; do
  cargo run --locked --release --quiet -p "${fmu/_/-}" --bin "$fmu-describe" -- --out "$tmp/$fmu" > /dev/null
  cp "$tmp/$fmu/modelDescription.xml" "modelDescription/$fmu.xml"
  echo "modelDescription/$fmu.xml"
done
