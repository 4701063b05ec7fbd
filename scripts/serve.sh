#!/bin/sh
# Serve the dashboard as the container does (Dockerfile CMD), configured from the environment:
#   ALLOWED_ORIGIN      host:port browsers use (required), ADDRESS (default 0.0.0.0), PORT (default 5006)
#   ROTOR_BASIC_AUTH    a password, or the path of a JSON file of user: password pairs (it must exist: a value
#                       ending in .json or holding a / is a path); turns the login page on (app/auth.py)
#   ROTOR_COOKIE_SECRET required with ROTOR_BASIC_AUTH: signs the login cookie (at least 32 bytes)
#   ROTOR_LOGIN_LIFETIME_S, ROTOR_LOGIN_FAIL_DELAY_S, ROTOR_LOGIN_MAX_FAILURES, ROTOR_LOGIN_LOCKOUT_S: app/auth.py
#   ROTOR_BEHIND_PROXY  1: served behind a reverse proxy that sets X-Forwarded-For and X-Forwarded-Proto (and
#                       overwrites a client's): --use-xheaders, so logins back off per client, and the cookie is
#                       Secure when the proxy speaks TLS. Never without such a proxy (a client could forge them)
#   Secrets stay in the environment (the auth module reads them); none is put on the server's command line.
#   ROTOR_MAX_WORKERS, ROTOR_WARM_WORKERS, ROTOR_WORKER_MAX_MB, ROTOR_IDLE_RECLAIM_S, ROTOR_WORKER_NICE: app/worker.py
#   PYTHON              the interpreter with rotor-core[app] (default: python)
set -eu
cd "$(dirname "$0")/.."
: "${ALLOWED_ORIGIN:?set ALLOWED_ORIGIN to the host:port browsers use}"
set -- app/dashboard.py --address "${ADDRESS:-0.0.0.0}" --port "${PORT:-5006}" \
  --allow-websocket-origin "$ALLOWED_ORIGIN" --liveness --num-threads 2 \
  --check-unused-sessions 1000 --unused-session-lifetime 5000 --plugins rotor_dashboard.downloads \
  --websocket-max-message-size 1000000
case "${ROTOR_BEHIND_PROXY:-0}" in
  1) set -- "$@" --use-xheaders ;;
  0|"") ;;
  *) echo "ROTOR_BEHIND_PROXY must be 1 or 0, got ${ROTOR_BEHIND_PROXY}" >&2; exit 2 ;;
esac
if [ -n "${ROTOR_BASIC_AUTH:-}" ]; then
  if [ "$(printf %s "${ROTOR_COOKIE_SECRET:-}" | wc -c)" -lt 32 ]; then
    echo "ROTOR_BASIC_AUTH is set: set ROTOR_COOKIE_SECRET to at least 32 bytes (it signs the login cookie)" >&2
    exit 2
  fi
  case "$ROTOR_BASIC_AUTH" in
    *.json|*/*)
      if [ ! -f "$ROTOR_BASIC_AUTH" ]; then
        echo "ROTOR_BASIC_AUTH names the users file $ROTOR_BASIC_AUTH, which does not exist" >&2
        exit 2
      fi ;;
  esac
  export PANEL_COOKIE_SECRET="$ROTOR_COOKIE_SECRET"  # the server signs cookies with it; read from the environment
  set -- "$@" --auth-module app/auth.py
fi
exec "${PYTHON:-python}" -m panel serve "$@"
