#!/usr/bin/env bash
# Create (or refresh) the project's Python environment in .venv: pinned fmpy, pytest, numpy and
# their dependencies from requirements.txt. Re-installs only when requirements.txt changed.
set -euo pipefail
cd "$(dirname "$0")/.."

python=${PYTHON:-python3}
venv=.venv
stamp=$venv/.requirements.sha256
want=$(sha256sum requirements.txt | cut -d' ' -f1)

if [[ -x $venv/bin/python && -f $stamp && $(cat "$stamp") == "$want" ]]; then
  exit 0
fi

if ! "$python" -c 'import sys; sys.exit(sys.version_info < (3, 10))'; then
  echo "setup-python: fmpy needs Python ≥ 3.10, found $("$python" --version 2>&1)" >&2
  exit 1
fi
echo "setup-python: creating $venv with the pinned requirements (first run takes a minute)" >&2
rm -rf "$venv"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r requirements.txt
"$venv/bin/python" -c 'import fmpy, numpy, pytest; print("setup-python: fmpy", fmpy.__version__, "numpy", numpy.__version__, "pytest", pytest.__version__)' >&2
echo "$want" > "$stamp"
