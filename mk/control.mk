# Control law (issue 3): the AVR cycle benchmark of one control step, and the model maps.
#   make control-bench   build/bench/control_cycles.json (simavr, cycle-accurate)
#   make control-maps    build/plots/*.png: det L_G h (Fig. A1), pressure maps (Figs. 5-7, 9)
#   make control-phases  build/bench/control_phases.txt: cycles of the law's building blocks
.PHONY: control-bench control-bench-check control-maps control-phases

CTL_BENCH_DIR := $(BUILD)/bench
CTL_BENCH_ELF := $(CTL_BENCH_DIR)/control_bench.elf
CTL_BENCH_GEN := $(CTL_BENCH_DIR)/gen
CTL_SOURCES   := $(wildcard firmware/control/*.c)
# the settings' defaults (params/exo_digit.toml) for the bench's default configuration
CTL_BENCH_SOURCES := $(CTL_SOURCES) firmware/core/settings.c
CTL_HEADERS   := $(wildcard firmware/control/*.h) firmware/core/settings.h
CTL_AVR_FLAGS := -mmcu=atmega2560 -DF_CPU=16000000UL -Os -std=gnu11 -Wall -Wextra -Werror \
                 -ffunction-sections -fdata-sections -Wl,--gc-sections

$(CTL_BENCH_GEN)/exo_params.h: params/exo_digit.toml tools/gen_params.py
	python3 tools/gen_params.py $< $@

$(CTL_BENCH_GEN)/control_bench_inputs.h: host
	@mkdir -p $(CTL_BENCH_GEN)
	$(BUILD)/host/control_maps --bench-header $@

$(CTL_BENCH_ELF): $(CTL_BENCH_SOURCES) $(CTL_HEADERS) bench/control/control_bench_avr.c bench/control/avr_bench_io.h \
                  $(CTL_BENCH_GEN)/exo_params.h $(CTL_BENCH_GEN)/control_bench_inputs.h
	avr-gcc $(CTL_AVR_FLAGS) -Ifirmware -I$(CTL_BENCH_GEN) -o $@ \
	  $(CTL_BENCH_SOURCES) bench/control/control_bench_avr.c -lm
	avr-size $@

$(CTL_BENCH_DIR)/control_cycles.json: $(CTL_BENCH_ELF) tools/control/bench_report.py
	timeout 300 simavr -m atmega2560 -f 16000000 $< 2> $(CTL_BENCH_DIR)/control_bench.log >&2 || true
	python3 tools/control/bench_report.py $(CTL_BENCH_DIR)/control_bench.log $@ --elf $<

control-bench: $(CTL_BENCH_DIR)/control_cycles.json
	@cat $<

CTL_PHASES_ELF := $(CTL_BENCH_DIR)/control_phases.elf
$(CTL_PHASES_ELF): $(CTL_BENCH_SOURCES) $(CTL_HEADERS) bench/control/control_phases_avr.c bench/control/avr_bench_io.h \
                   $(CTL_BENCH_GEN)/exo_params.h $(CTL_BENCH_GEN)/control_bench_inputs.h
	avr-gcc $(CTL_AVR_FLAGS) -Ifirmware -I$(CTL_BENCH_GEN) -o $@ \
	  $(CTL_BENCH_SOURCES) bench/control/control_phases_avr.c -lm

control-phases: $(CTL_PHASES_ELF)
	timeout 120 simavr -m atmega2560 -f 16000000 $< 2>&1 | sed 's/\x1b\[[0-9;]*m//g' | \
	  grep -a '^ph ' | sed 's/^ph //; s/\.$$//' > $(CTL_BENCH_DIR)/control_phases.txt
	@cat $(CTL_BENCH_DIR)/control_phases.txt

# Quick check for `make test`: the JSON is produced and well formed (no speed assertion).
control-bench-check: $(CTL_BENCH_DIR)/control_cycles.json
	python3 tools/control/bench_report.py --check $<

control-maps: host deps-venv
	@mkdir -p $(BUILD)/plots
	$(BUILD)/host/control_maps $(BUILD)/plots
	$(PYTHON) tools/control/plot_maps.py $(BUILD)/plots

BENCH_TARGETS += control-bench
TEST_TARGETS  += control-bench-check
