# Two commands do all the set-up on a fresh machine:
#   make serve   install the explorer into .venv and serve it on http://localhost:5006
#   make test    install everything the tests need (incl. Debian's chromium) and run them all
SHELL := /bin/bash
VENV ?= .venv
PORT ?= 5006
# Panel 1.10+ needs Python 3.12; fall back to python3 (3.11 resolves Panel 1.9).
PYTHON ?= $(shell if PYENV_VERSION=3.12.1 python3.12 --version >/dev/null 2>&1; then echo "env PYENV_VERSION=3.12.1 python3.12"; elif command -v python3.12 >/dev/null 2>&1; then echo python3.12; else echo python3; fi)
PYTEST_ARGS ?=
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: serve test typecheck lint docs bench chromium nginx clean

$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install -q --upgrade pip

$(VENV)/.app: pyproject.toml | $(VENV)/bin/python
	$(VENV)/bin/python -m pip install -q -e '.[app]'
	touch $@

$(VENV)/.test: pyproject.toml | $(VENV)/bin/python
	$(VENV)/bin/python -m pip install -q -e '.[app,test]'
	touch $@

chromium:
	@if [ ! -x /usr/bin/chromium ]; then \
	  $(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq chromium >/dev/null; fi
	@/usr/bin/chromium --version

# nginx for the reverse-proxy test (tests/browser/test_proxy.py, deploy/run.sh)
nginx:
	@if [ ! -x /usr/sbin/nginx ]; then \
	  $(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq nginx-light >/dev/null; fi
	@/usr/sbin/nginx -v

# the serving flags of the Docker image (docs/hosting.md): processes, warm start, prompt
# end of abandoned sessions; SEGCORE_EXPLORER_WORKERS / _MAX_SESSIONS / _JOB_SECONDS apply
PROCS ?= 2
serve: $(VENV)/.app
	SEGCORE_EXPLORER_WORKERS=$${SEGCORE_EXPLORER_WORKERS:-1} $(VENV)/bin/panel serve app --setup app/security.py --port $(PORT) --address 127.0.0.1 --allow-websocket-origin=localhost:$(PORT) --allow-websocket-origin=127.0.0.1:$(PORT) --liveness --num-procs $(PROCS) --warm --check-unused-sessions 2000 --unused-session-lifetime 10000

test: $(VENV)/.test chromium nginx docs
	$(VENV)/bin/ruff check segcore app tests benchmarks examples
	$(VENV)/bin/ruff format --check segcore app tests benchmarks examples
	MYPY_CACHE_DIR=$${TMPDIR:-/tmp}/segcore-mypy $(VENV)/bin/mypy segcore
	@# compile the numba kernels once into the tests' cache (tests/conftest.py), not once per worker
	NUMBA_CACHE_DIR=$${TMPDIR:-/tmp}/segcore-numba $(VENV)/bin/python -m segcore.numerics.warm
	$(VENV)/bin/python -m pytest -n 2 --dist loadgroup -q -rfEs $(PYTEST_ARGS)

# the type checker on segcore alone (config in pyproject.toml [tool.mypy]; also run by `test`)
typecheck: $(VENV)/.test
	$(VENV)/bin/mypy segcore

lint: $(VENV)/.test
	$(VENV)/bin/ruff check segcore app tests benchmarks examples
	$(VENV)/bin/ruff format --check segcore app tests benchmarks examples

# the documentation site (API reference + user guide + examples); warnings are errors
DOCS_OUT ?= build/docs
docs: $(VENV)/.test
	$(VENV)/bin/python -m sphinx -W --keep-going -q -b html -d $(DOCS_OUT)/.doctrees docs $(DOCS_OUT)/html
	@echo "documentation: $(DOCS_OUT)/html/index.html"

bench: $(VENV)/.test
	for f in benchmarks/bench_*.py; do $(VENV)/bin/python $$f; done

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache build
