# gasgrain: every target sets itself up from nothing (venv, pinned dependencies, Eigen,
# the C++ core) and does nothing that is already up to date.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
BIN := $(VENV)/bin
DEPS_STAMP := $(VENV)/.deps-installed
BUILD_STAMP := $(VENV)/.gasgrain-installed
CPP_BUILD := build/cpp
SOURCES := $(shell find dem_core fem_gas meshes coupling gasgrain -type f -not -path '*/__pycache__/*' 2>/dev/null) \
           CMakeLists.txt pyproject.toml
CPP_SOURCES := $(shell find dem_core tests/cpp -type f \( -name '*.hpp' -o -name '*.cpp' -o -name 'CMakeLists.txt' \) 2>/dev/null) CMakeLists.txt

.PHONY: setup demo test test-py test-cpp bench validate clean

setup: $(BUILD_STAMP)

$(DEPS_STAMP): requirements.txt
	@python=$$(scripts/find_python.sh) && echo "using $$python" && \
	  { [ -x $(PY) ] || $$python -m venv $(VENV); }
	$(BIN)/pip install -q --disable-pip-version-check -r requirements.txt
	@touch $@

$(BUILD_STAMP): $(DEPS_STAMP) $(SOURCES)
	@scripts/ensure_eigen.sh
	$(BIN)/pip install -q --disable-pip-version-check --no-build-isolation --no-deps .
	@touch $@

demo: $(BUILD_STAMP)
	$(BIN)/gasgrain run demos/scenes/fluidised_bed.toml

test: test-cpp test-py

test-py: $(BUILD_STAMP)
	$(PY) -m pytest -q tests

$(CPP_BUILD)/build.ninja: $(DEPS_STAMP) CMakeLists.txt
	@scripts/ensure_eigen.sh
	$(BIN)/cmake -S . -B $(CPP_BUILD) -G Ninja -DCMAKE_MAKE_PROGRAM=$(abspath $(BIN)/ninja) \
	  -DCMAKE_BUILD_TYPE=Release -DGASGRAIN_PYTHON=OFF -DGASGRAIN_TESTS=ON >/dev/null

test-cpp: $(CPP_BUILD)/build.ninja $(CPP_SOURCES)
	$(BIN)/cmake --build $(CPP_BUILD)
	$(BIN)/ctest --test-dir $(CPP_BUILD) --output-on-failure

bench: $(BUILD_STAMP)
	$(PY) -m benchmarks.dem_throughput --peer liggghts
	$(PY) -m benchmarks.gas_step
	$(PY) -m benchmarks.locate
	$(PY) -m benchmarks.dt_stability
	$(PY) -m benchmarks.time_vs_error
	$(PY) -m benchmarks.cell_size
	$(PY) -m benchmarks.cell_size --kernel 1
	$(PY) -m benchmarks.cell_size --coarse-grain
	$(PY) -m benchmarks.coarse_grain_packing
	$(PY) -m benchmarks.features
	$(PY) -m benchmarks.coarse_grain_speedup
	$(PY) -m benchmarks.held_forces_limit
	$(PY) -m benchmarks.parallel
	$(PY) -m benchmarks.bed_parallel

validate: $(BUILD_STAMP)
	$(PY) -m pytest -q tests --runslow

clean:
	rm -rf build $(VENV) results
