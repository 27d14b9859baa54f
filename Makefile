# make        set up (a local .venv unless a virtual environment is active),
#             verify every identity and regenerate generated/
# make test   the whole test suite, one process per core (pytest-xdist)
# make check  fail if generated/ is stale (quick: run it before every commit)
# make bench  speed, instruction counts and operation counts of the generated C, beside
#             the peers that are installed (libeigen3-dev; pip install -e '.[bench]'); then
#             the Opti problems beside hand-written formulations and GTSAM (QUICK=1: the
#             fast formulations only), and rbm_casadi beside cyecca and liecasadi
# make report the accuracy of every function for generated/REPORT.md (plots); only
#             the modules whose C changed are measured again (tests/report.py --all: all)
# make bounds proved rounding-error bounds of the generated C, for the functions the
#             analysis covers so far (generated/report/bounds.json, derive/bounds.py)
# make size   code size and stack per function on Cortex-M4F and Cortex-M0
# make fuzz   fuzz every module for 10 minutes (make test fuzzes for one)
SHELL := /bin/bash
export PYTHONHASHSEED := 0

ifdef VIRTUAL_ENV
PY := python
ENV_DIR := $(VIRTUAL_ENV)
else
PY := .venv/bin/python
ENV_DIR := .venv
endif
INSTALLED := $(ENV_DIR)/.rbm-installed
SOURCES := $(shell find derive -name '*.py') $(wildcard templates/*.j2) pyproject.toml README.md $(wildcard docs/*.md) $(wildcard generated/report/accuracy.json)
# A stamp: generated/ is up to date with SOURCES.
GENERATED := $(ENV_DIR)/.rbm-generated

.PHONY: all generate test check bench size fuzz report bounds clean
all: generate

$(INSTALLED): pyproject.toml
	@if [ -z "$$VIRTUAL_ENV" ] && [ ! -x .venv/bin/python ]; then \
	    echo "creating .venv"; python3 -m venv .venv; fi
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	@$(PY) -m pip install -q -e '.[opti]' || echo "GTSAM or liecasadi not installed: tests/test_opti.py and tests/test_casadi_peers.py skip their comparisons"
	@touch $@

generate: $(INSTALLED) $(GENERATED)

$(GENERATED): $(SOURCES) $(INSTALLED)
	$(PY) -m derive
	@touch $@

test: $(INSTALLED)
	$(PY) -m pytest -n auto --dist loadfile

check: $(INSTALLED)
	$(PY) -m derive --check

bench: $(INSTALLED)
	$(PY) bench/run.py
	$(PY) bench/own.py
	$(PY) bench/opti.py $(if $(QUICK),--quick)
	$(PY) bench/casadi_peers.py

size: $(INSTALLED)
	$(PY) tests/firmware.py size

bounds: $(INSTALLED)
	$(PY) -m derive.bounds
	$(PY) -m derive --skip-verify

report: $(INSTALLED)
	@$(PY) -c 'import matplotlib' 2>/dev/null || $(PY) -m pip install -q -e '.[test,report]'
	$(PY) tests/report.py

fuzz: $(INSTALLED)
	RBM_FUZZ_SECONDS=$${RBM_FUZZ_SECONDS:-600} $(PY) -m pytest tests/test_fuzz.py::test_fuzz

clean:
	rm -rf build .pytest_cache
