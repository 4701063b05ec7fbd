# The dashboard, served headless. Build: docker build -t rotor-dashboard .
# Run:   docker run -p 5006:5006 -e ALLOWED_ORIGIN=myhost:5006 rotor-dashboard
# With a login page (anything reachable by others):
#        docker run -p 5006:5006 -e ALLOWED_ORIGIN=myhost:5006 -e ROTOR_BASIC_AUTH='a long password' \
#          -e ROTOR_COOKIE_SECRET="$(python3 -c 'import secrets; print(secrets.token_hex(32))')" rotor-dashboard
# The base image is pinned to the Python the lock file was made with (scripts/lock.sh records it); refresh
# both together: bash scripts/lock.sh, edit the tag below, rebuild.
FROM python:3.11.7-slim-bookworm

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    NUMBA_CACHE_DIR=/home/rotor/.numba-cache \
    ALLOWED_ORIGIN=localhost:5006 \
    PORT=5006 \
    ROTOR_MAX_WORKERS=2 \
    ROTOR_WORKER_MAX_MB=1500 \
    ROTOR_IDLE_RECLAIM_S=10 \
    ROTOR_WORKER_NICE=0

RUN useradd --create-home --uid 10001 rotor
WORKDIR /srv/rotor
COPY pyproject.toml README.md LICENSE ./
COPY requirements ./requirements
COPY rotor_core ./rotor_core
COPY app ./app
COPY assets ./assets
COPY scripts/serve.sh ./scripts/serve.sh
# Exact versions from the lock (constraints), so every build of this commit runs the same code.
RUN pip install -c requirements/constraints.txt '.[app]'

USER rotor
# Compile the numba kernel into the user's cache at build time, so the first session does not wait for it.
RUN python -c "from rotor_core import RotorParams, Simulation; Simulation(RotorParams.preset('paper')).advance(10)"

EXPOSE 5006
# /liveness is answered by the server itself (no document is built): it never blocks on a session.
HEALTHCHECK --interval=30s --timeout=5s --start-period=40s --retries=3 \
  CMD python -c "import os, sys, urllib.request; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:%s/liveness' % os.environ.get('PORT', '5006'), timeout=4).status == 200 else 1)"
# One worker process per active session, at most ROTOR_MAX_WORKERS (give the container that many cores and
# about 300 MB + ROTOR_MAX_WORKERS x 250 MB of memory); scripts/serve.sh reads the settings above.
CMD ["sh", "scripts/serve.sh"]
