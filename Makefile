# seqspa: setup, demo, tests, benchmarks. `make test` is what CI runs.
PYTHON      ?= python3
VENV        := .venv
PY          := $(VENV)/bin/python
APT_PACKAGES := libeigen3-dev libgtest-dev libbenchmark-dev
BUILD_DIR   := build/wheel
JOBS        ?= 2

SOURCES := $(shell find cpp seqspa assets -type f -not -name '*.pyc' 2>/dev/null) CMakeLists.txt pyproject.toml

.PHONY: setup apt demo test test-cpp test-python test-sanitize bench campaign campaign-ycb stubs clean

setup: $(VENV)/.installed

apt:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	  elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	  else echo "seqspa: please install the Debian packages:$$missing (sudo apt-get install$$missing)"; exit 1; fi; \
	fi

$(VENV)/.venv-ok:
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	touch $@

# Build requirements (and example-robot-data, which the ctest configuration reads) are installed into
# the venv so the build can reuse build/wheel (incremental)
# and its ctest suite; the extension and the tests then link the same pin/coal wheels.
$(VENV)/.installed: $(VENV)/.venv-ok $(SOURCES) | apt
	$(PY) -m pip install -q "scikit-build-core>=0.10" "pybind11>=2.12" cmeel cmeel-urdfdom-headers \
	    "pin==4.1.0" "coal==3.0.3" example-robot-data ninja "cmake>=3.20"
	CMAKE_BUILD_PARALLEL_LEVEL=$(JOBS) $(PY) -m pip install -q --no-build-isolation \
	    -Cbuild-dir=$(BUILD_DIR) -Ccmake.define.SEQSPA_BUILD_TESTS=ON -Ccmake.define.SEQSPA_BUILD_BENCH=ON \
	    ".[dev,bench,ray,viz]"
	touch $@

demo: setup
	$(VENV)/bin/seqspa demo

test: setup
	$(VENV)/bin/ctest --test-dir $(BUILD_DIR) --output-on-failure -j$(JOBS)
	$(VENV)/bin/pytest tests
	$(VENV)/bin/mypy  # seqspa/ and baselines/ with the _core stubs ([tool.mypy] in pyproject.toml)

# Regenerate the type stubs of the C++ extension (seqspa/_core.pyi) from the built module.
stubs: setup
	$(PY) tests/test_core_stubs.py --write

# The C++ core and its GoogleTest suite under AddressSanitizer + UBSan (Debug flags at -O1, so Eigen's
# asserts are on too; -O0 ran the suite for over an hour here, -O1 in 9 s), in its own build dir; no
# Python extension. Any sanitizer report fails the run. The suite runs as one process. CI runs it.
SANITIZE_DIR := build/sanitize
test-sanitize: setup
	$(VENV)/bin/cmake -S . -B $(SANITIZE_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" \
	    -DSEQSPA_BUILD_TESTS=ON -DSEQSPA_BUILD_PYTHON=OFF -DSEQSPA_SANITIZE=ON \
	    -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV)/bin/ninja) -DPython_EXECUTABLE=$(abspath $(PY))
	$(VENV)/bin/cmake --build $(SANITIZE_DIR) -j$(JOBS) --target seqspa_tests
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	    $(SANITIZE_DIR)/seqspa_tests

bench: setup
	mkdir -p build/bench
	$(PY) -m seqspa.bench.kinematics --binary $(BUILD_DIR)/seqspa_bench --json build/bench/kinematics.json
	$(PY) -m seqspa.bench.prediction --json build/bench/prediction.json
	$(PY) -m seqspa.bench.planner --corpus default --scenes 200 --seed 0 --json build/bench/planner.json
	$(PY) -m seqspa.bench.grasping --json build/bench/grasping.json

# Table 1: every method (the paper's four and the baselines) on every condition (1-7 and issue 16's 8-10)
# and object, resumable.
CAMPAIGN_DIR    ?= build/campaign
CAMPAIGN_TRIALS ?= 10
campaign: setup
	$(VENV)/bin/seqspa bench run --conditions 1-10 --objects all --trials $(CAMPAIGN_TRIALS) --seed 0 \
	    --methods full,one_grasp,no_prediction,no_prediction_one_grasp,ompl_toppra,ruckig,pbvs --out $(CAMPAIGN_DIR)
	$(VENV)/bin/seqspa bench report $(CAMPAIGN_DIR)

# The five real YCB scans of $(YCB_DIR) as user objects (issue 20): copied under their YCB ids (so they
# get the YCB masses and do not shadow the shipped stand-ins), built with 150 candidates, then `full` on
# conditions 1-5, 4 trials each, deterministic.
YCB_DIR ?= ../shared/ycb
YCB_IDS := 003_cracker_box 005_tomato_soup_can 006_mustard_bottle 010_potted_meat_can 021_bleach_cleanser
campaign-ycb: setup
	mkdir -p build/ycb5
	for id in $(YCB_IDS); do name=$${id#*_}; cp $(YCB_DIR)/$$name/$$name.obj build/ycb5/$$id.obj; done
	$(VENV)/bin/seqspa grasps build build/ycb5/*.obj --out build/ycb5 --candidates 150 --trials 20 --seed 0 \
	    --workers $(JOBS)
	$(VENV)/bin/seqspa bench run --objects build/ycb5 --conditions 1-5 --methods full --trials 4 --seed 0 \
	    --deterministic --out build/ycb5_campaign
	$(VENV)/bin/seqspa bench report build/ycb5_campaign

clean:
	rm -rf build $(VENV) _skbuild dist *.egg-info
