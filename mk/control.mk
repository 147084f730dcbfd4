# Control law (issue 3): the AVR cycle benchmark of one control step, and the model maps.
#   make control-bench   build/bench/control_cycles.json (simavr, cycle-accurate)
#   make control-maps    build/plots/*.png: det L_G h (Fig. A1), pressure maps (Figs. 5-7, 9)
#   make control-phases  build/bench/control_phases.txt: cycles of the law's building blocks
.PHONY: control-bench control-bench-check control-maps control-phases control-kernels-check

CTL_BENCH_DIR := $(BUILD)/bench
CTL_BENCH_ELF := $(CTL_BENCH_DIR)/control_bench.elf
CTL_BENCH_GEN := $(CTL_BENCH_DIR)/gen
# as in the AVR image: the kernels' assembly instead of their C twin (control/ctl_kernels.h)
CTL_KERNEL_TWIN := firmware/control/ctl_kernels.c
CTL_KERNEL_ASM  := $(wildcard firmware/hal/avr/ctl_*.S)
CTL_SOURCES   := $(filter-out $(CTL_KERNEL_TWIN),$(wildcard firmware/control/*.c)) $(CTL_KERNEL_ASM)
# the settings' defaults (params/exo_digit.toml) for the bench's default configuration
CTL_BENCH_SOURCES := $(CTL_SOURCES) firmware/core/settings.c
CTL_HEADERS   := $(wildcard firmware/control/*.h) firmware/core/settings.h
# as the image is compiled (mk/avr.mk's AVR_CFLAGS: -mcall-prologues changes the cycles too)
CTL_AVR_FLAGS := -mmcu=atmega2560 -DF_CPU=16000000UL -Os -std=gnu11 -Wall -Wextra -Werror \
                 -mcall-prologues -ffunction-sections -fdata-sections -Wl,--gc-sections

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

# The image's objects of the kernels' assembly (mk/avr.mk lists them among its sources).
$(AVR_DIR)/obj/hal/avr/%.o: firmware/hal/avr/%.S mk/avr.mk | deps-apt
	@mkdir -p $(dir $@)
	$(AVR_CC) $(AVR_CFLAGS) -MMD -MP -c $< -o $@

# The kernels' assembly against their C twins, bit for bit, on simavr (tests/control/kernels_avr.c).
CTL_KERNELS_ELF := $(CTL_BENCH_DIR)/control_kernels_test.elf
CTL_KERNELS_N   := 26 # kernels the program checks: fewer lines means it stopped early
$(CTL_KERNELS_ELF): tests/control/kernels_avr.c $(CTL_KERNEL_TWIN) $(CTL_KERNEL_ASM) $(CTL_HEADERS) \
                    bench/control/avr_bench_io.h $(CTL_BENCH_GEN)/exo_params.h
	@mkdir -p $(CTL_BENCH_DIR)
	avr-gcc $(CTL_AVR_FLAGS) -Ifirmware -Ibench/control -I$(CTL_BENCH_GEN) -o $@ \
	  tests/control/kernels_avr.c firmware/control/ctl_math.c firmware/control/second_order.c $(CTL_KERNEL_ASM) -lm

control-kernels-check: $(CTL_KERNELS_ELF)
	@timeout 300 simavr -m atmega2560 -f 16000000 $< 2>&1 | sed 's/\x1b\[[0-9;]*m//g; s/\.$$//' | \
	  grep -a '^kernels \|^mismatch \|^done' > $(CTL_BENCH_DIR)/control_kernels.txt || true
	@cat $(CTL_BENCH_DIR)/control_kernels.txt
	@awk '/^kernels / { n++; if ($$3 == 0 || $$4 != 0) bad++ } /^done/ { done = 1 } \
	  END { if (!done || n < $(CTL_KERNELS_N) || bad) { print "control-kernels-check: FAILED (" n " kernels, " bad+0 " with mismatches, done " done+0 ")"; exit 1 } \
	        print "control-kernels-check: " n " kernels bit-identical to their C twins" }' $(CTL_BENCH_DIR)/control_kernels.txt

# Quick check for `make test`: the JSON is produced and well formed (no speed assertion).
control-bench-check: $(CTL_BENCH_DIR)/control_cycles.json
	python3 tools/control/bench_report.py --check $<

control-maps: host deps-venv
	@mkdir -p $(BUILD)/plots
	$(BUILD)/host/control_maps $(BUILD)/plots
	$(PYTHON) tools/control/plot_maps.py $(BUILD)/plots

BENCH_TARGETS += control-bench
TEST_TARGETS  += control-bench-check control-kernels-check
