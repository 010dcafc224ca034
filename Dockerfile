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
FROM python:3.12-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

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

HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:5006/liveness', timeout=4).status == 200 else 1)"]

CMD ["panel", "serve", "app", "--address", "0.0.0.0", "--port", "5006", "--liveness", "--allow-websocket-origin", "localhost:5006"]
