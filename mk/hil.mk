# Host-in-the-loop (issue 4): the native firmware in closed loop on the simulated finger.
#   make hil                       the paper's trajectory: RMSE table, build/hil/<run>/ with
#                                  summary.json, telemetry.csv, plots; build/hil/latest -> it
#   make hil ARGS='--law paper --feedforward off --seed 3 --fault leak@8 ...'
#   make bench-hil                 real-time factor of the default run: build/bench/hil.json
.PHONY: hil bench-hil hil-build

HIL_RUN := $(BUILD)/hil/$(shell date +%Y%m%d-%H%M%S)

# Only what a run needs: the runner and the native firmware (not every test binary).
hil-build: deps-apt $(CMAKE_BUILD)/CMakeCache.txt
	@cmake --build $(CMAKE_BUILD) --target hil exo -j$(JOBS)

hil: hil-build deps-venv
	@build/host/hil --out $(HIL_RUN) $(ARGS)
	@ln -sfn $(notdir $(HIL_RUN)) $(BUILD)/hil/latest
	@$(PYTHON) tools/hil_plots.py $(HIL_RUN)

bench-hil: hil-build deps-venv
	@$(PYTHON) tools/hil_bench.py --out $(BUILD)/bench/hil.json

BENCH_TARGETS += bench-hil
