# libFuzzer targets of the serial link (tests/fuzz/): the console/link as a whole over the
# test fakes, and the frame decoder.
#   make fuzz         each target FUZZ_SECONDS (default 60) s; a crash, leak or hang fails
#   make fuzz-short   a few seconds each; part of `make test`
FUZZ_DIR      := $(BUILD)/fuzz
FUZZ_CC       := clang-14
FUZZ_CFLAGS   := -g -O1 -std=gnu11 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
                 -Ifirmware -Itests/link -I$(CMAKE_BUILD)/gen
FUZZ_SECONDS  ?= 60
FUZZ_SHORT_SECONDS ?= 4
FUZZ_LINK_C   := $(filter-out firmware/link/ref_sink.c,$(wildcard firmware/link/*.c))
FUZZ_SETTINGS_C := $(if $(wildcard firmware/core/settings.c),firmware/core/settings.c,tests/link/fakes/fake_settings.c)
FUZZ_TARGETS  := console_fuzz frame_fuzz

.PHONY: fuzz fuzz-short fuzz-build

$(FUZZ_DIR)/console_fuzz: tests/fuzz/console_fuzz.c $(FUZZ_LINK_C) tests/link/fakes/fake.c $(FUZZ_SETTINGS_C) | host
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) $^ -lm -o $@

$(FUZZ_DIR)/frame_fuzz: tests/fuzz/frame_fuzz.c firmware/link/frame.c firmware/link/crc16.c firmware/link/messages.c | host
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) $^ -lm -o $@

fuzz-build: $(addprefix $(FUZZ_DIR)/,$(FUZZ_TARGETS))

# $(1) target, $(2) seconds. The corpus grows under build/fuzz/corpus/, seeded from tests/fuzz/seeds/.
define fuzz_run
	@mkdir -p $(FUZZ_DIR)/corpus/$(1)
	set -o pipefail; cd $(FUZZ_DIR) && ./$(1) -max_total_time=$(2) -timeout=10 -rss_limit_mb=2048 \
	  -print_final_stats=1 -artifact_prefix=$(abspath $(FUZZ_DIR))/$(1)- \
	  corpus/$(1) $(abspath tests/fuzz/seeds/$(1)) 2>&1 | grep -E '^(stat::|==|SUMMARY|Done)' | tail -8
endef

fuzz: fuzz-build
	$(call fuzz_run,console_fuzz,$(FUZZ_SECONDS))
	$(call fuzz_run,frame_fuzz,$(FUZZ_SECONDS))

fuzz-short: fuzz-build
	$(call fuzz_run,console_fuzz,$(FUZZ_SHORT_SECONDS))
	$(call fuzz_run,frame_fuzz,$(FUZZ_SHORT_SECONDS))

TEST_TARGETS += fuzz-short
