# RNEA engine (issue 5): benchmark. Its tests run in `make test` through ctest and pytest.
#   make bench-rnea        Table 2 on this machine: build/bench/rnea.json, rnea_fig4.png, docs/rnea.md
#   make bench-rnea-quick  a smoke run of the same pipeline (seconds)
# Pinocchio (PyPI `pin`) is installed into .venv here only, and timed through its C++ headers
# (header-only build with clang, as REFERENCE.md describes).
.PHONY: bench-rnea bench-rnea-quick rnea-pinocchio

PIN_PREFIX = $(VENV)/lib/python3.11/site-packages/cmeel.prefix
PIN_FLAGS  = -std=c++17 -O3 -march=native -DNDEBUG -I$(PIN_PREFIX)/include -I/usr/include/eigen3 \
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12

rnea-pinocchio: deps-venv
	@$(PYTHON) -c "import pinocchio" 2>/dev/null || $(PYTHON) -m pip install -q pin

$(BUILD)/bench/pin_bench: tools/rnea/pin_bench.cpp | rnea-pinocchio
	@mkdir -p $(@D)
	clang++-14 $(PIN_FLAGS) $< -o $@ -lpthread

bench-rnea: host $(BUILD)/bench/pin_bench
	$(PYTHON) tools/rnea/bench.py

bench-rnea-quick: host $(BUILD)/bench/pin_bench
	$(PYTHON) tools/rnea/bench.py --quick --doc $(BUILD)/bench/rnea_quick.md \
	  --json $(BUILD)/bench/rnea_quick.json --png $(BUILD)/bench/rnea_quick.png

BENCH_TARGETS += bench-rnea
