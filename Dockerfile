# The dashboard, served headless. Build: docker build -t rotor-dashboard .
# Run:   docker run -p 5006:5006 -e ALLOWED_ORIGIN=localhost:5006 rotor-dashboard
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    NUMBA_CACHE_DIR=/home/rotor/.numba-cache \
    ALLOWED_ORIGIN=localhost:5006 \
    PORT=5006

RUN useradd --create-home --uid 10001 rotor
WORKDIR /srv/rotor
COPY pyproject.toml README.md ./
COPY rotor_core ./rotor_core
COPY app ./app
COPY assets ./assets
RUN pip install '.[app]'

USER rotor
# Compile the numba kernel into the user's cache at build time, so the first session does not wait for it.
RUN python -c "from rotor_core import RotorParams, Simulation; Simulation(RotorParams.preset('paper')).advance(10)"

EXPOSE 5006
HEALTHCHECK --interval=30s --timeout=5s --start-period=40s --retries=3 \
  CMD python -c "import os, sys, urllib.request; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:%s/liveness' % os.environ.get('PORT', '5006'), timeout=4).status == 200 else 1)"
# Simulations run in one worker process per session (not in the server's threads); --num-threads only
# serves the few blocking callbacks (downloads). --liveness answers /liveness for the health check.
CMD ["sh", "-c", "exec panel serve app/dashboard.py --address 0.0.0.0 --port ${PORT} --allow-websocket-origin ${ALLOWED_ORIGIN} --liveness --num-threads 2 --check-unused-sessions 5000 --unused-session-lifetime 15000"]
