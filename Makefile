# Two commands for users: `make run` (scenario 1, default settings) and `make test`.
# Both bootstrap .venv (from requirements.txt) and the colcon build, and skip what is done.
SHELL := /bin/bash
PYTHON ?= python3.11
VENV := .venv
VENV_STAMP := $(VENV)/.installed
BUILD_STAMP := install/.built
SOURCES := $(shell find src -type f \( -name '*.py' -o -name 'package.xml' -o -name 'setup.cfg' \) -not -path '*/test/*' 2>/dev/null) $(wildcard config/*.yaml)
ENV := source scripts/env.sh

.PHONY: all venv build run sweep test bench clean

all: build

$(VENV_STAMP): requirements.txt
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
	@touch $@

venv: $(VENV_STAMP)

$(BUILD_STAMP): $(VENV_STAMP) $(SOURCES)
	source $(VENV)/bin/activate && export AMENT_PREFIX_PATH=$(CURDIR)/$(VENV) && \
	  colcon --log-base log build --symlink-install --event-handlers console_cohesion- summary- \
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
#   make sweep ARGS='config/sweeps/loss_latency.yaml --out runs/sweeps/loss_latency --workers 2'
sweep: $(BUILD_STAMP)
	$(ENV) && auv_sweep $(ARGS)

# The whole test suite: unit tests of the pure core and the real-process node tests.
test: $(BUILD_STAMP)
	$(ENV) && python -m pytest $(PYTEST_ARGS)

bench: $(BUILD_STAMP)
	$(ENV) && python -m auv_bringup.bench $(ARGS)

clean:
	rm -rf build install log
