#!/usr/bin/env bash
# Make (or reuse) a virtual environment per Python, install rotor-core with its test extras (and, as root on
# Debian, the chromium the browser tests drive), lint, then run the whole suite: physics/unit tests first, then
# the browser tests in their own pytest process (pytest-playwright leaves an event loop running that breaks
# later asyncio users).
# Pythons: python3; under CI (CI=true) also every CPython 3.12 pyenv has; or the list in ROTOR_TEST_PYTHONS
# (e.g. "python3 python3.12"). The lock's Python installs the locked versions, the others the newest releases.
set -euo pipefail
cd "$(dirname "$0")/.."
export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_ROOT_USER_ACTION=ignore
as_root() { [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; }
if ! command -v chromium >/dev/null 2>&1 && as_root; then
  echo "installing Debian's chromium for the browser tests"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi
if ! python3 -c 'import ensurepip' >/dev/null 2>&1 && as_root; then   # Debian's python3 needs python3-venv
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >/dev/null
fi

pythons=(python3)
if [ -n "${ROTOR_TEST_PYTHONS:-}" ]; then
  read -ra pythons <<< "$ROTOR_TEST_PYTHONS"
elif [ "${CI:-}" = true ]; then
  root=$( (command -v pyenv >/dev/null 2>&1 && pyenv root) || echo "${PYENV_ROOT:-$HOME/.pyenv}")
  for p in "$root"/versions/3.12*/bin/python3; do [ -x "$p" ] && pythons+=("$p"); done
  [ "${#pythons[@]}" -gt 1 ] || echo "note: no Python 3.12 under $root; testing python3 only"
fi

for py in "${pythons[@]}"; do
  version=$("$py" -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
  venv=.venv
  [ "$version" = "$(python3 -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')" ] || venv=".venv-py$version"
  echo "=== Python $version ($py) in $venv"
  "$py" -m venv "$venv"
  "$venv/bin/python" -m pip install -q -U pip
  # On the container's Python the suite runs the locked versions (requirements/constraints.txt, the ones the
  # image installs); on any other, the newest pip resolves.
  constraints=()
  lock_py=$(sed -n 's/.*on Python \([0-9]*\.[0-9]*\).*/\1/p' requirements/constraints.txt | head -1)
  [ "$version" = "$lock_py" ] && constraints=(-c requirements/constraints.txt)
  "$venv/bin/python" -m pip install -q -U -e '.[test]' "${constraints[@]}"
  "$venv/bin/python" -m pip list 2>/dev/null | grep -iE '^(numpy|scipy|numba|param|panel|bokeh|playwright) ' | tr -s ' ' | paste -sd ';' -
  "$venv/bin/ruff" check . && "$venv/bin/ruff" format --check .
  # the unit suite on every core (pytest-xdist; at most 4 processes): its tests share no state, and on two cores
  # it took 2 min 39 s against 5 min 0 s in one process (stop 33, one run each)
  unit_workers=(-n auto --maxprocesses 4)
  if [ ${#constraints[@]} -gt 0 ]; then
    # on the lock's Python the unit suite runs with numba's bounds checks on (an index outside an array raises
    # instead of writing past it), compiled afresh into a cache of its own; the other Pythons run it as users do
    NUMBA_BOUNDSCHECK=1 NUMBA_CACHE_DIR="$(mktemp -d)" "$venv/bin/python" -m pytest -q "${unit_workers[@]}"
  else
    "$venv/bin/python" -m pytest -q "${unit_workers[@]}"
  fi
  if [ "$py" = "${pythons[0]}" ]; then
    # the whole browser suite, on the first Python (python3): the tests that bound no time two at a time (a
    # Chromium and servers each, whole files per process so a file's server starts once), then the ones that
    # bound a time or measure load (marked `alone`) with nothing beside them. Stop 33, on two cores: 4 min 0 s
    # two at a time and 3 min 23 s alone, against 9 min 38 s for the whole suite in one process
    "$venv/bin/python" -m pytest -q --durations=10 -m "browser and not alone" -n 2 --dist loadfile tests/browser
    "$venv/bin/python" -m pytest -q --durations=10 -m "browser and alone" tests/browser
  else
    # a further Python (CI's 3.12, with the newest Panel and Bokeh) runs a browser smoke: the page loads without
    # console errors, a slider's run streams, and each way of serving shows the first view and runs a study (the
    # whole suite on two Pythons did not fit CI's 90 minutes: stop 32 timed out)
    "$venv/bin/python" -m pytest -q --durations=5 -m browser \
      tests/browser/test_dashboard.py::test_page_loads_without_console_errors \
      tests/browser/test_dashboard.py::test_slider_starts_a_run_whose_points_arrive_and_table_fills \
      tests/browser/test_serving_ways.py::test_first_view_and_a_study_run_however_it_is_served
  fi
done
