#!/bin/sh
# Serve the dashboard as the container does (Dockerfile CMD), configured from the environment:
#   ALLOWED_ORIGIN      host:port browsers use (required), ADDRESS (default 0.0.0.0), PORT (default 5006)
#   ROTOR_BASIC_AUTH    a password, or a JSON file of user: password pairs; turns the login page on
#   ROTOR_COOKIE_SECRET required with ROTOR_BASIC_AUTH: signs the login cookie (a long random string)
#   ROTOR_MAX_WORKERS, ROTOR_WORKER_MAX_MB, ROTOR_IDLE_RECLAIM_S, ROTOR_WORKER_NICE: see app/worker.py
#   PYTHON              the interpreter with rotor-core[app] (default: python)
set -eu
cd "$(dirname "$0")/.."
: "${ALLOWED_ORIGIN:?set ALLOWED_ORIGIN to the host:port browsers use}"
set -- app/dashboard.py --address "${ADDRESS:-0.0.0.0}" --port "${PORT:-5006}" \
  --allow-websocket-origin "$ALLOWED_ORIGIN" --liveness --num-threads 2 \
  --check-unused-sessions 1000 --unused-session-lifetime 5000
if [ -n "${ROTOR_BASIC_AUTH:-}" ]; then
  if [ -z "${ROTOR_COOKIE_SECRET:-}" ]; then
    echo "ROTOR_BASIC_AUTH is set: set ROTOR_COOKIE_SECRET too (a long random string)" >&2
    exit 2
  fi
  set -- "$@" --basic-auth "$ROTOR_BASIC_AUTH" --cookie-secret "$ROTOR_COOKIE_SECRET" \
    --basic-login-template assets/login.html --logout-template assets/logout.html
fi
exec "${PYTHON:-python}" -m panel serve "$@"
