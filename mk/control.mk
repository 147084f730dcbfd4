# Control law (issue 3): the AVR cycle benchmark of one control step, and the model maps.
#   make control-bench   build/bench/control_cycles.json (simavr, cycle-accurate)
#   make control-maps    build/plots/*.png: det L_G h (Fig. A1), pressure maps (Figs. 5-7, 9)
#   make control-phases  build/bench/control_phases.txt: cycles of the law's building blocks
#   make control-profile build/bench/profile_<config>.txt: one steady step's self cycles by function
.PHONY: control-bench control-bench-check control-maps control-phases control-kernels-check control-image-model-check

CTL_BENCH_DIR := $(BUILD)/bench
CTL_BENCH_ELF := $(CTL_BENCH_DIR)/control_bench.elf
CTL_BENCH_GEN := $(CTL_BENCH_DIR)/gen
# as in the AVR image: the kernels' assembly instead of their C twin (control/ctl_kernels.h)
CTL_KERNEL_TWIN := firmware/control/ctl_kernels.c
CTL_KERNEL_ASM  := $(wildcard firmware/hal/avr/ctl_*.S)
CTL_SOURCES   := $(filter-out $(CTL_KERNEL_TWIN),$(wildcard firmware/control/*.c)) $(CTL_KERNEL_ASM)
# the settings' defaults (params/exo_digit.toml) for the bench's default configuration
CTL_BENCH_SOURCES := $(CTL_SOURCES) firmware/core/settings.c
CTL_HEADERS   := $(wildcard firmware/control/*.h) firmware/core/settings.h firmware/hal/avr/ctl_asm.h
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
CTL_KERNELS_N   := 30 # kernels the program checks: fewer lines means it stopped early
$(CTL_KERNELS_ELF): tests/control/kernels_avr.c $(CTL_KERNEL_TWIN) $(CTL_KERNEL_ASM) $(CTL_HEADERS) \
                    bench/control/avr_bench_io.h $(CTL_BENCH_GEN)/exo_params.h
	@mkdir -p $(CTL_BENCH_DIR)
	avr-gcc $(CTL_AVR_FLAGS) -Ifirmware -Ibench/control -I$(CTL_BENCH_GEN) -o $@ \
	  tests/control/kernels_avr.c firmware/control/ctl_math.c firmware/control/kinematics.c $(CTL_KERNEL_ASM) -lm

control-kernels-check: $(CTL_KERNELS_ELF)
	@timeout 300 simavr -m atmega2560 -f 16000000 $< 2>&1 | sed 's/\x1b\[[0-9;]*m//g; s/\.$$//' | \
	  grep -a '^kernels \|^mismatch \|^done' > $(CTL_BENCH_DIR)/control_kernels.txt || true
	@cat $(CTL_BENCH_DIR)/control_kernels.txt
	@awk '/^kernels / { n++; if ($$3 == 0 || $$4 != 0) bad++ } /^done/ { done = 1 } \
	  END { if (!done || n < $(CTL_KERNELS_N) || bad) { print "control-kernels-check: FAILED (" n " kernels, " bad+0 " with mismatches, done " done+0 ")"; exit 1 } \
	        print "control-kernels-check: " n " kernels bit-identical to their C twins" }' $(CTL_BENCH_DIR)/control_kernels.txt

# The image's fixed-point model against the host build's, on a grid around the straight finger
# (tests/control/model_image_vs_host.c): each compiler folds the tables itself, avr-gcc 5.4 in
# 32-bit double; the pressures must agree within CTL_IMAGE_MODEL_PA (docs/control.md, "The
# tables in the image").
CTL_IMAGE_MODEL_ELF  := $(CTL_BENCH_DIR)/model_image_vs_host.elf
CTL_IMAGE_MODEL_HOST := $(CTL_BENCH_DIR)/model_image_vs_host
CTL_IMAGE_MODEL_PA   := 5
$(CTL_IMAGE_MODEL_ELF): tests/control/model_image_vs_host.c $(CTL_BENCH_SOURCES) $(CTL_HEADERS) \
                        bench/control/avr_bench_io.h $(CTL_BENCH_GEN)/exo_params.h
	avr-gcc $(CTL_AVR_FLAGS) -Ifirmware -Ibench/control -I$(CTL_BENCH_GEN) -o $@ $< $(CTL_BENCH_SOURCES) -lm
$(CTL_IMAGE_MODEL_HOST): tests/control/model_image_vs_host.c $(CTL_BENCH_SOURCES) $(CTL_KERNEL_TWIN) $(CTL_HEADERS) \
                         $(CTL_BENCH_GEN)/exo_params.h
	gcc -std=gnu11 -O2 -Wall -Wextra -Werror -Ifirmware -I$(CTL_BENCH_GEN) -o $@ $< \
	  $(filter %.c,$(CTL_BENCH_SOURCES)) $(CTL_KERNEL_TWIN) -lm

control-image-model-check: $(CTL_IMAGE_MODEL_ELF) $(CTL_IMAGE_MODEL_HOST)
	@timeout 120 simavr -m atmega2560 -f 16000000 $(CTL_IMAGE_MODEL_ELF) 2>&1 | sed 's/\x1b\[[0-9;]*m//g; s/\.$$//' | \
	  grep -a '^p \|^done' > $(CTL_BENCH_DIR)/model_image.txt || true
	@$(CTL_IMAGE_MODEL_HOST) > $(CTL_BENCH_DIR)/model_host.txt
	@awk -v pa=$(CTL_IMAGE_MODEL_PA) 'FNR == NR { if ($$1 == "p") host[$$2] = $$3 " " $$4 " " $$5; else done_h = 1; next } \
	  $$1 == "done" { done_i = 1; next } \
	  { n++; split(host[$$2], h, " "); if (!($$2 in host)) missing++; \
	    for (c = 1; c <= 3; c++) { d = ($$(c + 2) - h[c]) / 512.0; if (d < 0) d = -d; if (d > m[c]) m[c] = d } } \
	  END { if (!done_h || !done_i || n != length(host) || missing || m[1] > pa || m[2] > pa || m[3] > pa) { \
	          print "control-image-model-check: FAILED (" n " of " length(host) " configurations, largest |image - host| " \
	                m[1] + 0 " / " m[2] + 0 " / " m[3] + 0 " Pa, bound " pa " Pa)"; exit 1 } \
	        print "control-image-model-check: " n " configurations near q = 0, largest |image - host| " \
	              m[1] + 0 " / " m[2] + 0 " / " m[3] + 0 " Pa (bound " pa " Pa)" }' \
	  $(CTL_BENCH_DIR)/model_host.txt $(CTL_BENCH_DIR)/model_image.txt

# Quick check for `make test`: the JSON is produced and well formed (no speed assertion).
control-bench-check: $(CTL_BENCH_DIR)/control_cycles.json
	python3 tools/control/bench_report.py --check $<

control-maps: host deps-venv
	@mkdir -p $(BUILD)/plots
	$(BUILD)/host/control_maps $(BUILD)/plots
	$(PYTHON) tools/control/plot_maps.py $(BUILD)/plots

# ---- make control-profile: where one steady step's cycles go, function by function ----------
# tools/control/pc_profile runs bench/control/control_profile_avr.c in simavr and adds each
# instruction's cycles to its address while controller_step is open; profile_report.py sums
# them by function (self cycles: a callee's count for the callee), the first (warm-up) step left
# out. One file per configuration.
CTL_PC_PROFILE := $(CTL_BENCH_DIR)/pc_profile
CTL_PROFILE_CONFIGS := exact-defaults exact-kv0.5 paper-kv0.5 exact-kv-per-output
CTL_PROFILE_FLAGS_exact-defaults := -DPROFILE_LAW=LAW_EXACT
CTL_PROFILE_FLAGS_exact-kv0.5    := -DPROFILE_LAW=LAW_EXACT -DPROFILE_KV=0.5f -DPROFILE_KI=0.0f
CTL_PROFILE_FLAGS_paper-kv0.5    := -DPROFILE_LAW=LAW_PAPER -DPROFILE_KV=0.5f -DPROFILE_KI=0.0f
# kv (0.5, 0.6, 0.5): not one kv for every output, so the exact law's second-order start declines
# and the two Newton steps run every step (control-bench's kv-per-output configuration)
CTL_PROFILE_FLAGS_exact-kv-per-output := -DPROFILE_LAW=LAW_EXACT -DPROFILE_KV=0.5f -DPROFILE_KV_Y=0.6f -DPROFILE_KI=0.0f
.PHONY: control-profile control-profile-check
# the profiled programs stay (avr-objdump -d them to read a hot function instruction by instruction)
.SECONDARY: $(foreach c,$(CTL_PROFILE_CONFIGS),$(CTL_BENCH_DIR)/profile_$(c).elf)

$(CTL_PC_PROFILE): tools/control/pc_profile.c | deps-apt
	@mkdir -p $(CTL_BENCH_DIR)
	gcc -std=gnu11 -O2 -Wall -Wextra -Werror $$(pkg-config --cflags simavr) $< $$(pkg-config --libs simavr) -lelf -o $@

$(CTL_BENCH_DIR)/profile_%.elf: $(CTL_BENCH_SOURCES) $(CTL_HEADERS) bench/control/control_profile_avr.c \
                                $(CTL_BENCH_GEN)/exo_params.h $(CTL_BENCH_GEN)/control_bench_inputs.h
	avr-gcc $(CTL_AVR_FLAGS) $(CTL_PROFILE_FLAGS_$*) -Ifirmware -I$(CTL_BENCH_GEN) -o $@ \
	  $(CTL_BENCH_SOURCES) bench/control/control_profile_avr.c -lm

$(CTL_BENCH_DIR)/profile_%.txt: $(CTL_BENCH_DIR)/profile_%.elf $(CTL_PC_PROFILE) tools/control/profile_report.py
	avr-nm -n --defined-only $< > $(basename $@).nm
	timeout 120 $(CTL_PC_PROFILE) $< 0x$$(awk '$$3 == "controller_step" { print $$1 }' $(basename $@).nm) 1 > $(basename $@).hist
	python3 tools/control/profile_report.py $(basename $@).hist $(basename $@).nm "controller_step, $*" > $@

control-profile: $(foreach c,$(CTL_PROFILE_CONFIGS),$(CTL_BENCH_DIR)/profile_$(c).txt)
	@for f in $^; do head -22 $$f; tail -1 $$f; echo; done

# For `make test`: the profile holds the whole step (its total is control-phases' timed row for
# the same step, less the call's set-up: within 100 cycles), so no cycles go unattributed.
CTL_PROFILE_ROW := controller_step (paper, kv 0.5, steady)
control-profile-check: $(CTL_BENCH_DIR)/profile_paper-kv0.5.txt control-phases
	@awk -v row="$(CTL_PROFILE_ROW)" 'FNR == NR { if ($$2 == "total") total = $$1; next } \
	  index($$0, row) == 1 { timed = $$NF } \
	  END { d = total - timed; if (!timed || d < -100 || d > 100) { \
	          print "control-profile-check: FAILED (profile " total ", control-phases " timed ")"; exit 1 } \
	        print "control-profile-check: the profile holds the step (" total " cycles, timed " timed ")" }' \
	  $(CTL_BENCH_DIR)/profile_paper-kv0.5.txt $(CTL_BENCH_DIR)/control_phases.txt

BENCH_TARGETS += control-bench
TEST_TARGETS  += control-bench-check control-kernels-check control-profile-check control-image-model-check
