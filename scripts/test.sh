#!/usr/bin/env bash
# Install rotor-core with its test extras (and, as root on Debian, the chromium the browser tests drive),
# then run the whole suite: physics/unit tests first, then the browser tests in their own pytest process
# (pytest-playwright leaves an event loop running that breaks later asyncio users; see PANEL-NOTES).
set -euo pipefail
cd "$(dirname "$0")/.."
export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_ROOT_USER_ACTION=ignore
if ! command -v chromium >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
  echo "installing Debian's chromium for the browser tests"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi
python3 -m pip install -q -e '.[test]'
python3 -m pytest -q
python3 -m pytest -q -m browser tests/browser
