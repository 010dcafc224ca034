# The segcore explorer (Panel) in a small image.
#
#   docker build -t segcore-explorer .
#   docker run --rm -p 5006:5006 segcore-explorer          # then open http://localhost:5006/app
#
# Websocket origin: Bokeh/Panel accept the page's websocket only from the origins allowed here.
# The CMD allows localhost:5006 (the `docker run -p 5006:5006` case). To serve the explorer
# under another host name or port, set BOKEH_ALLOW_WS_ORIGIN (comma-separated host[:port]
# list; it takes precedence over the flag), e.g.
#   docker run -p 80:5006 -e BOKEH_ALLOW_WS_ORIGIN=explorer.example.org segcore-explorer
#
# Serving (docs/hosting.md): two server processes (--num-procs 2, one per core of the
# 2-core machine it is measured on), each with one worker thread for the finite-volume runs
# (SEGCORE_EXPLORER_WORKERS) and at most SEGCORE_EXPLORER_MAX_SESSIONS sessions (further
# visitors get a "busy, retry shortly" page); --warm imports everything before the first
# visitor; a closed tab's session (and its run) ends within 2 + 10 s.
FROM python:3.12-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    SEGCORE_EXPLORER_WORKERS=1 \
    SEGCORE_EXPLORER_MAX_SESSIONS=30 \
    SEGCORE_EXPLORER_JOB_SECONDS=120

RUN useradd --create-home --uid 10001 explorer
WORKDIR /home/explorer/segcore

# pinned dependencies first (cached layer), written by `python -m app.lock`
COPY requirements-app.lock ./
RUN pip install --no-deps -r requirements-app.lock

# the project: the segcore package (installed) and the app/ and static/ directories it serves
COPY pyproject.toml README.md ./
COPY segcore ./segcore
COPY app ./app
COPY static ./static
RUN pip install --no-deps . && chown -R explorer:explorer /home/explorer

# compile the numba kernels once into the installed package's cache (docs/numerics.md)
RUN python -m segcore.numerics.warm

USER explorer
EXPOSE 5006

# Sized from benchmarks/bench_load.py (docs/benchmarks.md, "Classroom load"): /liveness answered within
# 19 ms at most (p95 7 ms) while 30 sessions opened within 10 s on a quiet 2-core machine,
# and within 0.42 s during 100 open/close cycles; on a machine loaded by other jobs (load
# ≈ 10, an older server) it took up to 5.5 s. The timeout of 10 s covers that, the --warm
# start took 35 s at load ≈ 20, and three misses in a row mean a dead loop.
HEALTHCHECK --interval=30s --timeout=10s --start-period=90s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:5006/liveness', timeout=9).status == 200 else 1)"]

CMD ["panel", "serve", "app", "--address", "0.0.0.0", "--port", "5006", "--liveness", "--setup", "app/security.py", "--allow-websocket-origin", "localhost:5006", "--num-procs", "2", "--warm", "--check-unused-sessions", "2000", "--unused-session-lifetime", "10000"]
