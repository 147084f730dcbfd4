# Host-in-the-loop (issue 4): the native firmware in closed loop on the simulated finger.
#   make hil                       the paper's trajectory: RMSE table, build/hil/<run>/ with
#                                  summary.json, telemetry.csv, plots; build/hil/latest -> it
#   make hil ARGS='--law paper --feedforward off --seed 3 --fault leak@8 ...'
#   make bench-hil                 real-time factor of the default run: build/bench/hil.json
.PHONY: hil bench-hil

HIL_RUN := $(BUILD)/hil/$(shell date +%Y%m%d-%H%M%S)

hil: host deps-venv
	@build/host/hil --out $(HIL_RUN) $(ARGS)
	@ln -sfn $(notdir $(HIL_RUN)) $(BUILD)/hil/latest
	@$(PYTHON) tools/hil_plots.py $(HIL_RUN)

bench-hil: host deps-venv
	@$(PYTHON) tools/hil_bench.py --out $(BUILD)/bench/hil.json

BENCH_TARGETS += bench-hil
