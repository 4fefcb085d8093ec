# Two commands for users: `make run` (scenario 1, default settings) and `make test`.
# Both bootstrap .venv (from requirements.txt) and the colcon build, and skip what is done.
SHELL := /bin/bash
PYTHON ?= python3.11
VENV := .venv
VENV_STAMP := $(VENV)/.installed
BUILD_STAMP := install/.built
SOURCES := $(shell find src -type f \( -name '*.py' -o -name 'package.xml' -o -name 'setup.cfg' \
  -o -name '*.yaml' -o -name '*.msg' -o -name '*.srv' -o -name '*.action' \
  -o -name 'CMakeLists.txt' \) -not -path '*/test/*' 2>/dev/null)
# CMake args of the interface packages (ament_cmake + rosidl; ament_python packages ignore
# them): the venv's python, its copied headers and numpy (scripts/bootstrap_rosidl.sh),
# no ament_lint test set-up.  Absolute paths: CMake runs in build/<pkg>.
ROSIDL_CMAKE_ARGS = -DPython3_EXECUTABLE=$(CURDIR)/$(VENV)/bin/python3 \
  -DPython3_INCLUDE_DIR=$(CURDIR)/$(VENV)/include/python3.11 \
  -DPython3_NumPy_INCLUDE_DIR=$(CURDIR)/$(VENV)/lib/python3.11/site-packages/numpy/_core/include \
  -DBUILD_TESTING=OFF
ENV := source scripts/env.sh

.PHONY: all venv build run sweep test bench clean

all: build

# bootstrap_rosidl.sh after pip: Python headers into the venv, the message wheels' CMake
# exports made relocatable (a reinstalled wheel brings their foreign paths back).
$(VENV_STAMP): requirements.txt scripts/bootstrap_rosidl.sh
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
	bash scripts/bootstrap_rosidl.sh $(VENV)
	@touch $@

venv: $(VENV_STAMP)

$(BUILD_STAMP): $(VENV_STAMP) $(SOURCES)
	source $(VENV)/bin/activate && export AMENT_PREFIX_PATH=$(CURDIR)/$(VENV) && \
	  colcon --log-base log build --symlink-install --event-handlers console_cohesion- summary- \
	    --cmake-args $(ROSIDL_CMAKE_ARGS) \
	  > log/colcon-build.out 2>&1 || { cat log/colcon-build.out; exit 1; }
	@touch $@

build: $(BUILD_STAMP)

log:
	@mkdir -p log
$(BUILD_STAMP): | log

# Scenario 1 with the default settings (see README for options).
run: $(BUILD_STAMP)
	$(ENV) && bash scripts/run_formation.sh $(ARGS)

# A batch sweep of seeded runs (README "Sweeps"), e.g.
#   make sweep ARGS='src/auv_sweep/config/sweeps/loss_latency.yaml --out runs/sweeps/loss_latency --workers 2'
sweep: $(BUILD_STAMP)
	$(ENV) && auv sweep $(ARGS)

# The whole test suite: unit tests of the pure core and the real-process node tests.
# Two pytest-xdist workers: one runs the node-graph tests one after the other, the other
# every other test file (auv_common.testing.lanes).  PYTEST_ARGS='-n 0': one process.
test: $(BUILD_STAMP)
	$(ENV) && python -m pytest -n 2 --dist loadfile $(PYTEST_ARGS)

bench: $(BUILD_STAMP)
	$(ENV) && python -m auv_bringup.bench $(ARGS) && python -m auv_sweep.bench --out bench/sweep.json

clean:
	rm -rf build install log
