#!/usr/bin/env bash
# Create (or refresh) the project's Python environment in .venv: pinned fmpy, pytest, numpy, pin
# (Pinocchio), example-robot-data and their dependencies from requirements.txt. Re-installs only
# when requirements.txt changed.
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
# example-robot-data ships only data (no Python module): its URDFs are under the distribution's
# cmeel.prefix/share/example-robot-data/robots (tests/python/test_robot_pinocchio.py finds them the same way).
"$venv/bin/python" -c 'import importlib.metadata as md, fmpy, numpy, pytest, pinocchio; erd = md.distribution("example-robot-data"); print("setup-python: fmpy", fmpy.__version__, "numpy", numpy.__version__, "pytest", pytest.__version__, "pin", pinocchio.__version__, "example-robot-data", erd.version, erd.locate_file("cmeel.prefix/share/example-robot-data/robots"))' >&2
echo "$want" > "$stamp"
