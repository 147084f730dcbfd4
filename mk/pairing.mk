# The AVR image against the native firmware over several seeds (tools/avr/hil_seeds.py): both
# runs of a seed start the trajectory on the same tick of the world (--start-at, --run-at), the
# table of AVR / native per seed and pooled. Each AVR run takes 1-2 min here: not in make test.
#   make hil-avr-seeds                          seeds 1-4, --accel-cal off
#   make hil-avr-seeds HIL_AVR_SEEDS='1 2' HIL_AVR_SEEDS_ARGS='--shifts 4'
.PHONY: hil-avr-seeds

HIL_AVR_SEEDS      ?= 1 2 3 4
HIL_AVR_SEEDS_ARGS ?=

hil-avr-seeds: host firmware deps-venv
	$(PYTHON) tools/avr/hil_seeds.py --seeds $(HIL_AVR_SEEDS) --jobs $(JOBS) $(HIL_AVR_SEEDS_ARGS)

# Telemetry pairing on the AVR image (frames a tick late): a 0.3 s run against the harness's
# own record of each frame's step (tests/host_sim/sim/test_pairing_avr.py, ~10 s).
.PHONY: test-pairing-avr
test-pairing-avr: host firmware deps-venv
	EXO_AVR_HIL=1 $(PYTHON) -m pytest tests/host_sim/sim/test_pairing_avr.py
TEST_TARGETS += test-pairing-avr
