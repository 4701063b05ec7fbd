#!/usr/bin/env bash
# Install rotor-core with its test extras and run the whole test suite: unit/physics tests first, then the
# browser tests in their own pytest process (pytest-playwright leaves an event loop running, see PANEL-NOTES).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install -q -e '.[test]'
python3 -m pytest -q
if ls tests/browser/test_*.py >/dev/null 2>&1; then
  python3 -m pytest -q -m browser tests/browser
fi
