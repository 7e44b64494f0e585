# hsgm: two commands from a fresh clone — `make demo` and `make test`.
SHELL := /bin/bash
VENV ?= .venv
PYTHON ?= python3
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
SOURCES := pyproject.toml setup.py $(wildcard src/hsgm/sim/*.cpp src/hsgm/sim/*.h)
APT_PACKAGES := librecast-dev libembree-dev libusb-1.0-0 g++
TEST_APT_PACKAGES := chromium  # the report test opens pages in headless Chromium

.PHONY: demo test test-yolo lint system-deps test-system-deps install dev yolo clean

demo: $(VENV)/.core
	$(VENV)/bin/hsgm demo

test: $(VENV)/.dev | test-system-deps
	$(VENV)/bin/pytest

test-yolo: $(VENV)/.yolo
	$(VENV)/bin/pytest -m yolo

lint: $(VENV)/.dev
	$(VENV)/bin/ruff check src tests
	$(VENV)/bin/mypy

# System libraries: Recast/Detour for the navmesh extension, Embree 3 for the renderer, libusb for Open3D.
system-deps:
	@$(MAKE) --no-print-directory apt-install PACKAGES="$(APT_PACKAGES)"

test-system-deps:
	@$(MAKE) --no-print-directory apt-install PACKAGES="$(TEST_APT_PACKAGES)"

apt-install:
	@missing=""; for p in $(PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then SUDO=""; elif command -v sudo >/dev/null; then SUDO=sudo; else \
	    echo "hsgm: please install these Debian packages as root:$$missing" >&2; exit 2; fi; \
	  echo "hsgm: installing$$missing"; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing >/dev/null \
	    || { echo "hsgm: apt-get could not install$$missing; install them by hand" >&2; exit 2; }; \
	fi

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip

$(VENV)/.core: $(SOURCES) | system-deps $(PY)
	$(PIP) install -q -e .
	@touch $@

$(VENV)/.dev: $(SOURCES) | system-deps $(PY)
	$(PIP) install -q -e '.[dev,viz,ray]'
	@touch $(VENV)/.core $@

$(VENV)/.yolo: $(VENV)/.dev
	$(PIP) install -q -e '.[dev,viz,ray,yolo]'
	@touch $@

install: $(VENV)/.core
dev: $(VENV)/.dev
yolo: $(VENV)/.yolo

clean:
	rm -rf build src/*.egg-info src/hsgm/sim/*.so
