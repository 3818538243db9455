# One Makefile for people, CI and pre-commit: fmt, lint, test, bench.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
# Two stamps: what the main job needs (make demo: the build and three runtime
# packages, nothing outside .venv) and, on top, what the tests and lints need
# (make test / make lint: test and lint tools, every optional extra, a browser).
DEMO_STAMP := $(VENV)/.demo-stamp
TEST_STAMP := $(VENV)/.test-stamp
export VIRTUAL_ENV := $(abspath $(VENV))

.PHONY: all venv venv-test build wheel wheel-check fmt lint test test-rust test-python bench demo clean

all: test

$(DEMO_STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet "maturin>=1.16,<2" "numpy>=2.0" "typer>=0.12" "drawsvg>=2.3"
	touch $(DEMO_STAMP)

$(TEST_STAMP): $(DEMO_STAMP)
	$(PIP) install --quiet "pytest>=8" "hypothesis>=6.100" "jsonschema>=4" "mypy>=1.10" "ruff>=0.6"
	# The optional extras (pyproject's [project.optional-dependencies]), so that every
	# door is tested: PSDM_EXTRAS=required below turns a missing one into a failure.
	# rerun-sdk's [catalog] brings the dataframe API the tests read recordings with.
	$(PIP) install --quiet "scikit-learn>=1.6" "scipy>=1.11" "gymnasium>=1.0" "rosbags>=0.10" \
		"rerun-sdk[catalog]>=0.46" "selenium>=4.20" "ray>=2.9"
	# The replay's browser test: Debian's chromium and its driver (no downloaded browser),
	# installed for the tests only, and only where make runs as root (CI); elsewhere
	# the test says how to install them and is skipped unless PSDM_EXTRAS=required.
	@if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then \
		if command -v apt-get >/dev/null && [ "$$(id -u)" = 0 ]; then \
			DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium chromium-driver >/dev/null \
			|| (apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium chromium-driver >/dev/null); \
		else echo "note: no chromium; install Debian's chromium and chromium-driver for the browser test"; fi; \
	fi
	touch $(TEST_STAMP)

venv: $(DEMO_STAMP)

venv-test: $(TEST_STAMP)

# Release build of the extension, installed into the virtual environment.
build: venv
	$(VENV)/bin/maturin develop --release --quiet

# The wheel a user outside the repository installs: one abi3 wheel (CPython 3.10
# and later) with the extension, the example arenas, the replay's assets and the
# results schema, in dist/.
wheel: venv
	rm -rf dist
	$(VENV)/bin/maturin build --release --quiet -o dist

# The wheel installed into a clean venv of its own, outside the source tree (so
# that nothing in python/ is on the path), and the main job run from it: the proof
# that the package data ships. Only the wheel's own dependencies are installed.
WHEEL_VENV ?= $(abspath target/wheel-venv)
wheel-check: wheel
	rm -rf $(WHEEL_VENV)
	$(PYTHON) -m venv $(WHEEL_VENV)
	$(WHEEL_VENV)/bin/pip install --quiet dist/*.whl
	cd $(WHEEL_VENV) && PSDM_CACHE=off bin/psdm eval --suite aliasing --quiet -o results \
		&& bin/psdm show results/results.json --html results/replay.html --quiet \
		&& bin/python $(abspath scripts/check_wheel.py) results

fmt: venv-test
	cargo fmt --all
	$(VENV)/bin/ruff format python tests benches scripts
	$(VENV)/bin/ruff check --fix python tests benches scripts

lint: venv-test build
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets -- -D warnings
	$(VENV)/bin/ruff check python tests benches scripts
	$(VENV)/bin/ruff format --check python tests benches scripts
	$(PY) -m mypy.stubtest psdm._psdm --allowlist stubtest-allowlist.txt
	$(PY) -m mypy python/psdm python/psdm_cli

test-rust:
	cargo test --workspace --exclude psdm-py --release

test-python: venv-test build
	PSDM_EXTRAS=required $(PY) -m pytest -q

# The whole suite: cargo test, the release build, pytest.
test: test-rust test-python

bench: venv-test build
	VENV=$(VENV) bash benches/install_sdm.sh
	$(PY) benches/bench_memories.py
	$(PY) benches/bench_navigators.py
	$(PY) benches/bench_calls.py
	$(PY) benches/bench_recall.py
	cargo bench -p psdm-core --bench kanerva_scan
	cargo bench -p psdm-core --bench sdm_train
	cargo bench -p psdm-sim --bench nav_step

# The main job on the embedded defaults: the aliasing suite (seed figure 5) on the
# example arena that ships inside the package; results in results/, its cache of
# trained navigators inside .venv (nothing outside the clone but cargo's own cache).
demo: build
	PSDM_CACHE_DIR=$(abspath $(VENV))/navigator-cache $(VENV)/bin/psdm eval --suite aliasing -o results

clean:
	rm -rf $(VENV) target
