#!/usr/bin/env bash
# Refresh requirements/constraints.txt: the exact versions the container installs. Run on the Python the
# Dockerfile's base image carries (3.11), then rebuild the image:
#   bash scripts/lock.sh && docker build -t rotor-dashboard .
set -euo pipefail
cd "$(dirname "$0")/.."
py=${PYTHON:-python3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$py" -m venv "$tmp/venv"
"$tmp/venv/bin/python" -m pip install -q -U pip
"$tmp/venv/bin/python" -m pip install -q '.[app]'
mkdir -p requirements
{
  echo "# pip constraints for the container (Dockerfile): made by scripts/lock.sh on $("$tmp/venv/bin/python" -V 2>&1)"
  "$tmp/venv/bin/python" -m pip freeze --exclude-editable | grep -v '^rotor-core'
} > requirements/constraints.txt
echo "wrote requirements/constraints.txt ($(grep -vc '^#' requirements/constraints.txt) packages)"
