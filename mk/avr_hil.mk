# The real AVR image in the loop (host_sim/avr, docs/avr_hil.md): build/avr/exo.elf in simavr
# as the firmware of the simulator's closed loop (build/host/hil --firmware build/host/avr_exo).
#   make hil-avr      paper trajectory, native and AVR runs on the same seed: RMSE table, cycle
#                     table, summary.json + make hil's plots (tools/hil_plots.py) under
#                     build/hil-avr/<run>/ (native/ beside), + tracking.png, cycles.png
#   make bench        ... + build/bench/avr_cycles.json (bench-avr)
#   make test         ... + a 2 s closed loop on the image (test-avr-hil)
.PHONY: hil-avr bench-avr test-avr-hil

HIL_AVR_RUN    ?= paper
HIL_AVR_TRAJ   ?= paper
HIL_AVR_SEED   ?= 1
HIL_AVR_ARGS   ?=
# Both builds send $zero and $run on the same world tick (host_sim/sim --start-at/--run-at): the
# image boots and streams on its own clock, so unaligned the two runs would play the trajectory a
# few ticks apart against different noise (docs/hil.md). $run goes after the world's
# accelerometer sweep (over by 13 s), or at 1.5 s without it.
HIL_AVR_RUN_AT ?= $(if $(findstring --accel-cal off,$(HIL_AVR_ARGS)),1.5,13.5)
HIL_AVR_ALIGN  ?= --start-at 1.3 --run-at $(HIL_AVR_RUN_AT)
HIL_AVR_OUT    := $(BUILD)/hil-avr/$(HIL_AVR_RUN)
AVR_HIL_RUNNER := $(BUILD)/host/hil
AVR_EXO        := $(BUILD)/host/avr_exo
# The image, its map and where avr_exo reports (it is started by the world with no arguments).
avr_exo_env = EXO_AVR_ELF=$(abspath $(BUILD)/avr/exo.elf) \
              EXO_AVR_CYCLES_JSON=$(abspath $(1))/avr_cycles.json \
              EXO_AVR_STEPS_CSV=$(abspath $(1))/avr_steps.csv

hil-avr: host firmware deps-venv
	@mkdir -p $(HIL_AVR_OUT)/native
	$(AVR_HIL_RUNNER) --traj $(HIL_AVR_TRAJ) --seed $(HIL_AVR_SEED) --quiet \
	  --out $(HIL_AVR_OUT)/native $(HIL_AVR_ALIGN) $(HIL_AVR_ARGS)
	$(call avr_exo_env,$(HIL_AVR_OUT)) $(AVR_HIL_RUNNER) --firmware $(AVR_EXO) \
	  --traj $(HIL_AVR_TRAJ) --seed $(HIL_AVR_SEED) --quiet --out $(HIL_AVR_OUT) $(HIL_AVR_ALIGN) $(HIL_AVR_ARGS)
	$(PYTHON) tools/hil_plots.py $(HIL_AVR_OUT)/native
	$(PYTHON) tools/hil_plots.py $(HIL_AVR_OUT)
	$(PYTHON) tools/avr/hil_report.py --native $(HIL_AVR_OUT)/native --avr $(HIL_AVR_OUT) --plots

# The budget of the control steps (RUN) of a short closed loop on the paper trajectory;
# measured, never asserted. Without the world's accelerometer sweep (--accel-cal off): it would
# fill the first 9 s of RUN, so these steps are the trajectory's (docs/avr_hil.md).
$(BUILD)/bench/avr_cycles.json: host firmware
	@mkdir -p $(BUILD)/bench/avr-hil
	$(call avr_exo_env,$(BUILD)/bench/avr-hil) $(AVR_HIL_RUNNER) --firmware $(AVR_EXO) \
	  --traj paper --duration 4 --seed 1 --accel-cal off --quiet --out $(BUILD)/bench/avr-hil
	cp $(BUILD)/bench/avr-hil/avr_cycles.json $@
	@sed -n '/^AVR cycle budget/,/^static RAM/p' $(BUILD)/bench/avr-hil/firmware.log

bench-avr: $(BUILD)/bench/avr_cycles.json
.PHONY: $(BUILD)/bench/avr_cycles.json
BENCH_TARGETS += bench-avr

test-avr-hil: host firmware deps-venv
	EXO_AVR_HIL=1 $(PYTHON) -m pytest tests/avr/test_avr_closed_loop.py
TEST_TARGETS += test-avr-hil
