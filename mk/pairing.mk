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
