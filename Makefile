# conica — `make demo` and `make test` set up everything they need on a fresh
# Debian machine (system packages, a virtual environment, the build).

VENV      ?= .venv
PYTHON    ?= python3
PY        := $(VENV)/bin/python
PIP       := $(VENV)/bin/pip
CPP_BUILD ?= build/cpp
JOBS      ?= $(shell nproc)

.PHONY: all setup system-deps install test test-cpp test-python demo bench clean

all: install

system-deps:
	@bash tools/install-system-deps.sh

$(VENV)/.created:
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	touch $@

# The build requirements (pyproject.toml's [build-system]), installed once so
# that rebuilds reuse build/ instead of a fresh isolated environment.
$(VENV)/.deps: $(VENV)/.created pyproject.toml
	$(PIP) install -q "scikit-build-core>=0.10" "nanobind>=2.0"
	touch $@

setup: system-deps $(VENV)/.deps

# The package with its runtime and test dependencies.
install: setup
	$(PIP) install -q --no-build-isolation '.[test]'

test-cpp: setup
	cmake -S . -B $(CPP_BUILD) -G Ninja -DCONICA_BUILD_TESTS=ON -DCMAKE_BUILD_TYPE=Release > /dev/null
	cmake --build $(CPP_BUILD) -j $(JOBS)
	cd $(CPP_BUILD) && ctest --output-on-failure -j $(JOBS)

test-python: install
	cd tests && ../$(PY) -m pytest -q

test: test-cpp test-python

demo: install
	$(VENV)/bin/conica demo

bench: install
	cmake -S . -B build/bench -G Ninja -DCONICA_BUILD_BENCHMARKS=ON -DCMAKE_BUILD_TYPE=Release > /dev/null
	cmake --build build/bench -j $(JOBS)
	$(PY) benchmarks/run_all.py

clean:
	rm -rf build $(VENV)
