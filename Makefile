# hapsuit: every command installs what it needs first, on a fresh machine as on a used one.
#   make demo      the main job, on the simulated suit and robot
#   make test      every test suite (Rust, Python; firmware and web as they land)
#   make bench     benchmarks against the peers, ratios printed
#   make install   .venv/ with the package and its Rust extension built in release mode
#   make eval-arms arm motion capture on the MuJoCo subjects, beside the VQF reference
#   make soak      every cell of the fault matrix, 30 minutes at real time, the README's live commands
#                  10 + 10 times at real time (test-faults: the cells)

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
PYTHON_BASE ?= python3
VENV := $(CURDIR)/.venv
PY := $(VENV)/bin/python
export PYO3_PYTHON := $(PY)
export CARGO_TERM_COLOR := never
SHARED ?= $(abspath $(CURDIR)/../shared)
export HAPSUIT_SHARED := $(SHARED)
BROAD_PLOT_TRIAL ?= 32

.PHONY: all install venv test test-rust test-python bench demo clean

# Installs those of the Debian packages named in $(1) that are missing (apt-get update first),
# as root or through sudo; quiet when all are there. Every apt package the project needs goes
# through here, so a fresh machine (CI's) gets exactly what a used one has.
APT_ENSURE = missing=$$(for p in $(1); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null \
	  | grep -q '^install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then echo "installing Debian packages:" $$missing; \
	  SUDO=$$([ "$$(id -u)" = 0 ] || echo sudo); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq \
	    --no-install-recommends -o DPkg::Lock::Timeout=300 $$missing >/dev/null; fi

all: install

$(VENV)/.deps-installed: requirements.lock
	@test -x $(PY) || $(PYTHON_BASE) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --disable-pip-version-check -r requirements.lock
	@touch $@

venv: $(VENV)/.deps-installed

# maturin develop is a no-op for cargo when nothing changed; it always refreshes the install.
install: venv
	VIRTUAL_ENV=$(VENV) $(VENV)/bin/maturin develop --release --quiet >/dev/null  # pip's chatter; errors go to stderr
	@$(PY) -c "import hapsuit; print('hapsuit', hapsuit.__version__, 'installed in .venv')"

test: install test-rust test-python test-firmware test-web

test-rust:
	cargo test --release --workspace --exclude hapsuit-py --exclude hapsuit-bench

test-python: install
	$(PY) -m pytest -q

# --- orientation: criterion (Rust alone), then the Python-level run against vqf and imufusion ---
bench: install
	cargo bench -p hapsuit-bench --bench attitude
	$(PY) bench/orientation.py
	# --- robot kinematics: CLIK ---
	cargo bench -p hapsuit-bench --bench clik
	# --- arm motion capture ---
	$(PY) bench/process.py
	# --- live pipeline: latency and capacity (make bench-pipeline) ---
	$(MAKE) --no-print-directory bench-pipeline

# The main job: the simulated suit → live pipeline → simulated Baxter, about a minute (`hapsuit demo`).
demo: install
	$(VENV)/bin/hapsuit demo --out out/demo

# The orientation methods on the real BROAD recordings, beside vqf and a Madgwick MARG.
.PHONY: eval-broad
eval-broad: install
	$(VENV)/bin/hapsuit eval broad --plot out/broad_$(BROAD_PLOT_TRIAL).png --plot-trial $(BROAD_PLOT_TRIAL)

# Arm motion capture on the MuJoCo subjects (docs/mujoco-subjects.md): the report subjects made
# (kept when cached) and processed by both methods beside the VQF reference, the table printed.
.PHONY: eval-arms
eval-arms: install
	$(VENV)/bin/hapsuit eval arms --sweep out/mujoco --subjects report --plot out/eval_arms.png

clean:
	rm -rf target $(VENV) python/hapsuit/_core*.so

# --- web dashboard ---
.PHONY: web chromium
web/node_modules/.installed: web/package.json web/package-lock.json
	cd web && npm ci --no-audit --no-fund --loglevel=error
	@touch $@

web: web/node_modules/.installed

# The dashboard's Python tests serve the page's libraries.
test-python: web

# Debian's chromium drives the browser tests (playwright-core, no browser download).
chromium:
	@$(call APT_ENSURE,chromium)

# The page in headless chromium (node's test runner); screenshots land in web/test-artifacts/.
.PHONY: test-web
test-web: install web chromium
	cd web && HAPSUIT_PYTHON=$(PY) node --test --test-concurrency=1 tests/

# --- ROS 1, Baxter (issue 9) ---
# Debian's ROS 1 packages (../shared/notes/ros1-debian.md), installed only when missing, and the
# baxter_core_msgs classes generated from ros/baxter_core_msgs into build/ros/py (MD5s checked).
ROS_DEBS := python3-rospy python3-rosmaster python3-rostopic python3-genpy python3-genmsg \
	python3-std-msgs python3-sensor-msgs python3-geometry-msgs ros-std-msgs ros-geometry-msgs \
	ros-sensor-msgs python3-tf2-msgs ros-tf2-msgs
ROS_PY := $(CURDIR)/build/ros/py
.PHONY: ros ros-debs
ros: ros-debs $(ROS_PY)/baxter_core_msgs/__init__.py
ros-debs:
	@$(call APT_ENSURE,$(ROS_DEBS))
$(ROS_PY)/baxter_core_msgs/__init__.py: $(wildcard ros/baxter_core_msgs/msg/* ros/baxter_core_msgs/srv/*) python/hapsuit/ros/genmsgs.py | ros-debs
	/usr/bin/python3 python/hapsuit/ros/genmsgs.py ros/baxter_core_msgs $(ROS_PY)
test-python: ros
.PHONY: bench-ros
bench-ros: install ros
	$(PY) bench/ros_baxter.py

# --- firmware (firmware/README.md) ---
# Debian packages, installed only when missing: the image needs the cross compiler and newlib-nano,
# the host tests cmocka, the boot smoke test QEMU.
FW_IMAGE_PKGS := gcc-arm-none-eabi libnewlib-arm-none-eabi
FW_TEST_PKGS := libcmocka-dev qemu-system-arm
.PHONY: firmware test-firmware
firmware:
	@$(call APT_ENSURE,$(FW_IMAGE_PKGS))
	@$(MAKE) -s --no-print-directory -C firmware image
test-firmware: firmware install
	@$(call APT_ENSURE,$(FW_TEST_PKGS))
	@$(MAKE) -s --no-print-directory -C firmware test qemu-smoke interop INTEROP_PY=$(PY)

# --- every operator: hapsuit demo for 30 seeds and the README's live commands 10 x 2 (issue 21) ---
# About 40 min on the x3 clock; SOAK_ARGS="--seeds 5 --readme-runs 2" for a shorter one.
.PHONY: soak-demo
soak-demo: install
	$(VENV)/bin/python bench/soak_demo.py $(SOAK_ARGS)

# --- orientation: hapsuit's filter against the paper's, time per update (issue 8) ---
.PHONY: bench-hapsuit-filter
bench: bench-hapsuit-filter
bench-hapsuit-filter:
	cargo bench -p hapsuit-bench --bench hapsuit_filter

# --- live pipeline: latency and capacity on real UDP, beside a do-nothing receiver (issue 5) ---
# About 2 min per run (the simulated suit's calibration is 40 s of real time); HAPSUIT_BENCH_RUNS,
# HAPSUIT_BENCH_WINDOW_S, HAPSUIT_BENCH_STAGE_S, HAPSUIT_BENCH_FLOOR_S change it. By default both arms engaged,
# the run recorded and the dashboard's reads at 30 Hz (issue 18); HAPSUIT_BENCH_RECORD=0, HAPSUIT_BENCH_DASHBOARD_HZ=0,
# HAPSUIT_BENCH_BOTH_ARMS=0 turn each off.
.PHONY: bench-pipeline
bench-pipeline:
	cargo bench -p hapsuit-bench --bench pipeline

# --- the user guide (docs/, mkdocs.yml): MkDocs + Material in the project's venv ---
DOCS_STAMP := $(VENV)/.docs-installed
$(DOCS_STAMP): requirements-docs.lock $(VENV)/.deps-installed
	$(VENV)/bin/pip install --quiet --disable-pip-version-check -r requirements-docs.lock
	@touch $@
.PHONY: docs docs-figures wiring test-docs readme-picture flash flash-dry-run
# The figures drawn from the arm model, then the site; strict: any warning (a broken link) fails.
docs-figures: install
	$(PY) docs/gen/figures.py docs/img/generated
docs: install $(DOCS_STAMP) docs-figures
	NO_MKDOCS_2_WARNING=1 COLUMNS=100 $(VENV)/bin/mkdocs build --strict
	@echo "the guide: site/index.html"
# The wiring tables of firmware/README.md and docs/build/wiring.md, from firmware/src/hal/board.h.
wiring:
	python3 docs/gen/wiring.py
# The guide built, its wiring table current, its runnable examples run (docs/tests/).
test-docs: docs
	$(PY) -m pytest -q docs/tests
test: test-docs
# The dashboard picture of README.md and the guide, from the browser test's screenshot.
readme-picture: test-web
	cp web/test-artifacts/dashboard.png docs/img/dashboard.png
flash flash-dry-run: firmware
	@$(call APT_ENSURE,openocd)
	@$(MAKE) -s --no-print-directory -C firmware $@
# --- faults from outside the pipeline (issue 21): hapsuit sim-suit → hapsuit fault-proxy → the demo's
# pipeline. `make test` runs two cells (python/tests/test_fault_matrix.py); test-faults runs every cell
# (about a minute each); soak: every cell, then 30 minutes at real time with RSS and latency checked
# flat (slopes; samples in out/soak.json, plotted in out/soak.png), then the README's `hapsuit run` +
# `hapsuit sim-suit` 10 times without and 10 times with the dashboard at real time (bench/soak_demo.py
# --seeds 0, about 40 min; SOAK_README_RUNS changes it), then the clock sync against the boards'
# true clocks through the proxy in real time
# (crates/hapsuit-simsuit/tests/clock_sync_truth/real_time.rs: there the threads' wake-up latencies
# are one-way delays too, so it measures the machine's load as well as the code; `make test` holds
# the bounds on virtual time, clock_sync_truth/stepped.rs). Each part runs whatever the others did;
# the target fails if any failed.
SOAK_MINUTES ?= 30
SOAK_README_RUNS ?= 10
.PHONY: test-faults soak
test-faults: install
	@mkdir -p out
	$(PY) -m hapsuit.fault_matrix --json out/fault_matrix.json
soak: install
	@mkdir -p out
	failed=0; \
	$(PY) -m hapsuit.fault_matrix --soak-minutes $(SOAK_MINUTES) --json out/soak.json --plot out/soak.png || failed=1; \
	$(PY) bench/soak_demo.py --seeds 0 --readme-runs $(SOAK_README_RUNS) || failed=1; \
	cargo test --release -p hapsuit-simsuit --test clock_sync_truth -- --ignored --nocapture || failed=1; \
	exit $$failed
