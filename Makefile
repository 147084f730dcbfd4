# The exo-digit controller. `make help` lists the targets.
#
# Every part of the tree adds its targets in mk/<part>.mk and appends to:
#   TEST_TARGETS   run by `make test` (after the native build)
#   BENCH_TARGETS  run by `make bench`
SHELL := /bin/bash
.DEFAULT_GOAL := all
.DELETE_ON_ERROR:

BUILD       := build
CMAKE_BUILD := $(BUILD)/cmake
VENV        := .venv
PYTHON      := $(VENV)/bin/python
JOBS        ?= $(shell nproc)

TEST_TARGETS  :=
BENCH_TARGETS :=

.PHONY: all help deps deps-apt deps-venv host test test-ctest test-pytest bench clean

all: host

help:
	@echo "make deps      install Debian packages and the project's .venv (quick when done)"
	@echo "make host      native build: firmware on hal/sim, host_sim, rnea, tests"
	@echo "make firmware  AVR image build/avr/exo.elf/.hex with its size report"
	@echo "make flash PORT=/dev/ttyACM0   flash the MEGA 2560 through its bootloader"
	@echo "make hil       closed loop on the simulator: RMSE table, summary.json, plots"
	@echo "make test      every test suite"
	@echo "make bench     benchmarks (results under build/bench/)"

deps: deps-apt deps-venv
deps-apt:
	@tools/deps.sh apt
deps-venv: deps-apt
	@tools/deps.sh venv

# CMake is configured once; it re-globs sources itself (CONFIGURE_DEPENDS).
$(CMAKE_BUILD)/CMakeCache.txt: | deps-apt
	cmake -S . -B $(CMAKE_BUILD) -DCMAKE_BUILD_TYPE=Release -DEXO_BUILD_ROOT=$(abspath $(BUILD))

host: deps-apt $(CMAKE_BUILD)/CMakeCache.txt
	cmake --build $(CMAKE_BUILD) -j$(JOBS)

test-ctest: host
	cd $(CMAKE_BUILD) && ctest --output-on-failure -j$(JOBS)

test-pytest: host deps-venv
	$(PYTHON) -m pytest tests

include $(sort $(wildcard mk/*.mk))

test: test-ctest test-pytest $(TEST_TARGETS)
	@echo "make test: all suites passed"

bench: $(BENCH_TARGETS)

clean:
	rm -rf $(BUILD)
