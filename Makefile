# Set-up and the everyday commands. `make demo` and `make test` each build the virtual
# environment on first use (Python 3.11, ROS 2 Jazzy PyPI wheels, the package in editable mode).
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
STAMP   = $(VENV)/.installed

# DDS traffic stays on this machine; each make run picks its own domain (100-199, from the
# shell's PID) unless one is given, so parallel runs do not see each other's nodes.
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
ifndef ROS_DOMAIN_ID
ROS_DOMAIN_ID := $(shell echo $$(( $$$$ % 100 + 100 )))
endif
export ROS_DOMAIN_ID
# Compiled kernels are cached per version of their sources (kernel.py, dynamics.py): numba checks
# only the timestamp of a cached function's own file, not of the kernels inlined into it.
MODEL_HASH := $(shell cat rotor_bearing_sim/model/kernel.py rotor_bearing_sim/model/dynamics.py | sha1sum | cut -c1-12)
export NUMBA_CACHE_DIR ?= $(CURDIR)/.numba_cache/$(MODEL_HASH)

DURATION ?= 10
OUT      ?= demo_output
# the demo's Foxglove live view (spindle_live on ws://127.0.0.1:$(LIVE_PORT)); empty: none
LIVE_PORT ?= 8765

.PHONY: setup demo test test-fast bench soak reproduce clean constraints

setup: $(STAMP)

# The test environment is pinned: requirements/constraints.txt holds the versions the suite last
# passed with. `make constraints` re-resolves the ranges in a scratch venv and rewrites it.
REQUIREMENTS = -r requirements/ros-pypi.txt -r requirements/test.txt -r requirements/dataset.txt \
	-r requirements/live.txt

$(STAMP): setup.py requirements/ros-pypi.txt requirements/test.txt requirements/dataset.txt \
		requirements/live.txt requirements/constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -c requirements/constraints.txt $(REQUIREMENTS)
	$(BIN)/pip install -q -c requirements/constraints.txt -e . --config-settings editable_mode=compat
	touch $(STAMP)

constraints:
	rm -rf .venv-constraints
	$(PYTHON) -m venv .venv-constraints
	.venv-constraints/bin/pip install -q $(REQUIREMENTS) -e .
	{ sed -n '1,2p' requirements/constraints.txt; \
	  .venv-constraints/bin/pip freeze --exclude-editable | grep -vE '^(pip|setuptools|wheel)=='; \
	} > requirements/constraints.txt.new
	mv requirements/constraints.txt.new requirements/constraints.txt
	rm -rf .venv-constraints

demo: $(STAMP)
	$(BIN)/spindle_demo --duration $(DURATION) --out $(OUT) $(if $(LIVE_PORT),--live-port $(LIVE_PORT))

# every test, the 25 slowest named; test-fast: the quick ones (markers in setup.cfg)
test: $(STAMP)
	$(BIN)/python -m pytest -q --durations=25 test

test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -m "not (slow or ros or realtime or packaging)" test

bench: $(STAMP)
	$(BIN)/spindle_bench
	$(BIN)/python benchmarks/node_cost.py

reproduce: $(STAMP)
	$(BIN)/spindle_reproduce --out $(OUT)/reproduction

soak: $(STAMP)
	$(BIN)/python benchmarks/soak.py --minutes 10

clean:
	rm -rf $(VENV) .numba_cache build install log *.egg-info
