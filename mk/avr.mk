# The AVR image for the Arduino MEGA 2560: make firmware, make flash PORT=/dev/ttyACM0.
# Same sources as the native build, hal/avr instead of hal/sim; the build fails when static RAM
# (.data + .bss) exceeds AVR_RAM_LIMIT or flash (.text + .data) exceeds AVR_FLASH_LIMIT.
.PHONY: firmware flash firmware-size

AVR_DIR         := $(BUILD)/avr
AVR_CC          := avr-gcc
AVR_MCU         := atmega2560
AVR_RAM_LIMIT   := 4096
AVR_FLASH_LIMIT := 65536
# -mcall-prologues and --relax (rcall/rjmp where they reach) keep the image about 2.5 KB under
# the 64 KiB gate with the link and the control law's tables; the shared prologue costs a few
# cycles a call.
AVR_CFLAGS      := -mmcu=$(AVR_MCU) -DF_CPU=16000000UL -Os -std=gnu11 -Wall -Wextra -Werror \
                   -mcall-prologues -ffunction-sections -fdata-sections -Ifirmware -I$(AVR_DIR)/gen
AVR_LDFLAGS     := -mmcu=$(AVR_MCU) -Wl,--gc-sections -Wl,--relax
# the control kernels' assembly (hal/avr/ctl_*.S) replaces their portable C twin
AVR_SOURCES     := firmware/main.c $(sort $(filter-out firmware/control/ctl_kernels.c, \
                   $(wildcard firmware/core/*.c firmware/drivers/*.c firmware/control/*.c \
                   firmware/link/*.c firmware/hal/avr/*.c firmware/hal/avr/ctl_*.S)))
AVR_OBJECTS     := $(patsubst firmware/%.S,$(AVR_DIR)/obj/%.o,$(patsubst firmware/%.c,$(AVR_DIR)/obj/%.o,$(AVR_SOURCES)))
AVR_PARAMS_H    := $(AVR_DIR)/gen/exo_params.h

$(AVR_PARAMS_H): params/exo_digit.toml tools/gen_params.py
	python3 tools/gen_params.py $< $@

# The link, the sensor drivers and hal/avr are compiled for size: no inlining the compiler was not
# asked for, X not used as a base pointer (about 180 B of the 64 KiB gate; their hot paths are
# written inline or in assembly).
AVR_SIZE_OBJECTS := $(patsubst firmware/%.c,$(AVR_DIR)/obj/%.o,$(wildcard firmware/link/*.c \
                    firmware/hal/avr/*.c firmware/core/sensors.c firmware/drivers/mprls.c \
                    firmware/drivers/mpu6050.c firmware/drivers/tca9548a.c))
$(AVR_SIZE_OBJECTS): AVR_CFLAGS += -mstrict-X -fno-inline-small-functions

$(AVR_DIR)/obj/%.o: firmware/%.c $(AVR_PARAMS_H) mk/avr.mk | deps-apt
	@mkdir -p $(dir $@)
	$(AVR_CC) $(AVR_CFLAGS) -MMD -MP -c $< -o $@

-include $(AVR_OBJECTS:.o=.d)

$(AVR_DIR)/exo.elf: $(AVR_OBJECTS)
	$(AVR_CC) $(AVR_LDFLAGS) $^ -o $@ -lm

$(AVR_DIR)/exo.hex: $(AVR_DIR)/exo.elf
	avr-objcopy -O ihex -R .eeprom $< $@

firmware: $(AVR_DIR)/exo.hex firmware-size

firmware-size: $(AVR_DIR)/exo.elf
	@avr-size -C --mcu=$(AVR_MCU) $<
	@set -- $$(avr-size -B $< | awk 'NR==2 {print $$1, $$2, $$3}'); \
	 flash=$$(($$1 + $$2)); ram=$$(($$2 + $$3)); \
	 echo "firmware: flash $$flash / $(AVR_FLASH_LIMIT) B, static RAM $$ram / $(AVR_RAM_LIMIT) B"; \
	 if [ $$ram -gt $(AVR_RAM_LIMIT) ]; then echo "error: static RAM $$ram B exceeds $(AVR_RAM_LIMIT) B" >&2; exit 1; fi; \
	 if [ $$flash -gt $(AVR_FLASH_LIMIT) ]; then echo "error: flash $$flash B exceeds $(AVR_FLASH_LIMIT) B; the largest objects:" >&2; \
	   avr-nm --size-sort -S -t d $< | grep -i " t " | tail -8 >&2; exit 1; fi

PORT ?= /dev/ttyACM0
flash: $(AVR_DIR)/exo.hex
	@if [ ! -e "$(PORT)" ]; then \
	  echo "error: serial port $(PORT) not found: plug the MEGA 2560 in or pass PORT=/dev/ttyACMx" >&2; exit 1; fi
	avrdude -c wiring -p m2560 -P $(PORT) -b 115200 -D -U flash:w:$<:i

TEST_TARGETS += firmware

# ---- make bench: cycle counts of the loop arithmetic on the AVR, in simavr ------------------
.PHONY: bench-fw
AVR_CYCLES_SRC := firmware/bench/cycles.c firmware/core/fusion.c firmware/core/fixed_math.c firmware/core/settings.c \
                  firmware/drivers/valves.c firmware/drivers/valve_modulator.c firmware/hal/avr/hal_avr_pwm.c \
                  firmware/hal/avr/hal_avr_time.c firmware/link/text.c
$(AVR_DIR)/cycles.elf: $(AVR_CYCLES_SRC) $(AVR_PARAMS_H) | deps-apt
	$(AVR_CC) $(AVR_CFLAGS) $(AVR_LDFLAGS) $(AVR_CYCLES_SRC) -o $@ -lm

bench-fw: $(AVR_DIR)/cycles.elf
	@mkdir -p $(BUILD)/bench
	timeout 60 simavr -m $(AVR_MCU) -f 16000000 $< 2>&1 | tr -d '\r' | sed -n 's/^.*\(cycles at\|fusion\|one IMU\|valves\|text_float\)/\1/p' | sed 's/\.$$//' \
	  | tee $(BUILD)/bench/fw_cycles.txt

BENCH_TARGETS += bench-fw

# platformio.ini must at least parse (PlatformIO builds need its registry, unreachable here).
.PHONY: pio-check
pio-check:
	@if command -v pio >/dev/null 2>&1; then pio project config >/dev/null && echo "platformio.ini: parses"; \
	 elif [ -x $(VENV)/bin/pio ]; then $(VENV)/bin/pio project config >/dev/null && echo "platformio.ini: parses"; \
	 else echo "platformio.ini: pio not installed, parse check skipped"; fi

TEST_TARGETS += pio-check

# The size gate itself must bite: the same check with a limit below the image has to fail.
.PHONY: firmware-limits-check
firmware-limits-check: $(AVR_DIR)/exo.elf
	@if $(MAKE) --no-print-directory -s firmware-size AVR_RAM_LIMIT=64 >/dev/null 2>&1; then \
	  echo "error: the static RAM limit check did not fail at 64 B" >&2; exit 1; fi
	@if $(MAKE) --no-print-directory -s firmware-size AVR_FLASH_LIMIT=1024 >/dev/null 2>&1; then \
	  echo "error: the flash limit check did not fail at 1 KiB" >&2; exit 1; fi
	@echo "firmware: size limits enforced (checked with limits below the image)"

TEST_TARGETS += firmware-limits-check

# The image on simavr, its TWI wired to the bench models: boots, answers '?' on USART0, a dead
# bus and a missing IMU end in FAULT with their codes, the full rig reaches IDLE; valves safe.
.PHONY: firmware-smoke
AVR_HARNESS_SRC := tests/firmware/simavr/avr_harness.c $(sort $(wildcard host_sim/bench/*.c))
$(AVR_DIR)/avr_harness: $(AVR_HARNESS_SRC) $(AVR_PARAMS_H) | deps-apt
	@mkdir -p $(dir $@)
	gcc -std=gnu11 -O1 -Wall -Wextra -Werror $$(pkg-config --cflags simavr) -Ihost_sim/bench -Ifirmware \
	  -I$(AVR_DIR)/gen $(AVR_HARNESS_SRC) $$(pkg-config --libs simavr) -lelf -lm -o $@

firmware-smoke: $(AVR_DIR)/exo.elf $(AVR_DIR)/avr_harness
	@for s in none imu2-absent rig; do \
	  $(AVR_DIR)/avr_harness $(AVR_DIR)/exo.elf $$s 2>&1 | grep -v '^Loaded'; \
	  [ $${PIPESTATUS[0]} -eq 0 ] || exit 1; done

TEST_TARGETS += firmware-smoke
