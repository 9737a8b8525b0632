# supercav: the two everyday commands are `make run` and `make test`.
BUILD ?= build
# Debian's interpreter: its numpy, pandas, matplotlib and dask are the ones installed.
PYTHON ?= /usr/bin/python3
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=$(PYTHON)
# The build assembles the whole Python package (sources and extension) here.
export PYTHONPATH := $(CURDIR)/$(BUILD)/python$(if $(PYTHONPATH),:$(PYTHONPATH))

.PHONY: all deps configure build run test bench clean sanitize fuzz

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD)/build.ninja: | deps
	cmake -S . -B $(BUILD) -G Ninja $(CMAKE_FLAGS)

configure: $(BUILD)/build.ninja

build: configure
	cmake --build $(BUILD)

run: build
	$(BUILD)/apps/supercav simulate --out out/paper --force
	MPLBACKEND=Agg $(PYTHON) -m supercav.plot out/paper

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j 2

bench: build
	$(BUILD)/bench/supercav_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

clean:
	rm -rf $(BUILD) build-asan build-tsan out

# `make sanitize`: the whole suite under AddressSanitizer + UndefinedBehaviorSanitizer,
# then the threaded code (sweep, boundary, Python threads) under ThreadSanitizer.
# No LTO; toml++ compiled in with its assertions; SUPERCAV_SANITIZER tells the
# slowest CLI checks to use fewer runs (docs/robustness.md). The ASan+UBSan tree
# is clang's and also holds the fuzz targets (coverage instrumentation for
# libFuzzer costs the suite little), so `make fuzz` after it builds only those.
SANITIZE_CMAKE = -G Ninja -DCMAKE_BUILD_TYPE=Sanitize -DSUPERCAV_LTO=OFF -DSUPERCAV_TOML_HEADER_ONLY=ON \
	-DSUPERCAV_BUILD_BENCH=OFF -DPython_EXECUTABLE=$(PYTHON)
ASAN_CXXFLAGS = -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all
TSAN_CXXFLAGS = -O1 -g -fsanitize=thread
CONFIGURE_ASAN = cmake -S . -B build-asan $(SANITIZE_CMAKE) -DCMAKE_CXX_COMPILER=clang++ -DSUPERCAV_BUILD_PYTHON=OFF \
	-DSUPERCAV_FUZZ=ON "-DCMAKE_CXX_FLAGS=$(ASAN_CXXFLAGS)"
sanitize: | deps
	$(CONFIGURE_ASAN)
	cmake --build build-asan
	SUPERCAV_SANITIZER=address ASAN_OPTIONS=abort_on_error=1:detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir build-asan --output-on-failure -j 2
	cmake -S . -B build-tsan $(SANITIZE_CMAKE) "-DCMAKE_CXX_FLAGS=$(TSAN_CXXFLAGS)" \
	  -DSUPERCAV_PYTHON_PRELOAD=$$(gcc -print-file-name=libtsan.so)
	cmake --build build-tsan --target supercav sweep_test boundary_test supercav_python
	SUPERCAV_SANITIZER=thread TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
	  ctest --test-dir build-tsan --output-on-failure -j 2 -L threads

# `make fuzz`: libFuzzer (clang) on the scenario parser (with a parse -> to_toml ->
# parse round trip), the sweep parser and --set: every kept regression input is
# replayed, then each target fuzzes for FUZZ_SECONDS on inputs of at most
# FUZZ_MAX_LEN bytes (the 100 KB regressions would otherwise set the length).
# New corpus entries stay in build-asan/corpus; crashes land in build-asan/
# (keep them in fuzz/regressions/). FUZZ_RUNS bounds the inputs per target and
# FUZZ_SEED fixes libFuzzer's random choices (0: a new seed each time): CI uses
# both, so that from a fresh clone it tries the same inputs on every machine.
FUZZ_SECONDS ?= 60
FUZZ_MAX_LEN ?= 4096
FUZZ_RUNS ?= -1
FUZZ_SEED ?= 0
FUZZ_TARGETS = scenario sweep set
fuzz: | deps
	$(CONFIGURE_ASAN)
	cmake --build build-asan --target $(FUZZ_TARGETS:%=%_fuzz)
	for target in $(FUZZ_TARGETS); do \
	  build-asan/fuzz/$${target}_fuzz fuzz/regressions/$$target/* || exit 1; \
	  mkdir -p build-asan/corpus/$$target; \
	  build-asan/fuzz/$${target}_fuzz -max_total_time=$(FUZZ_SECONDS) -runs=$(FUZZ_RUNS) -seed=$(FUZZ_SEED) \
	    -max_len=$(FUZZ_MAX_LEN) -timeout=30 \
	    -rss_limit_mb=2048 -dict=fuzz/toml.dict -artifact_prefix=build-asan/$${target}- -print_final_stats=1 \
	    build-asan/corpus/$$target fuzz/corpus/$$target fuzz/regressions/$$target || exit 1; \
	done

# `make report`: every study in studies/, the boundary searches and the
# trajectories for the overlays, then out/report/report.md and the committed copy
# docs/results.md (with their figure folders). About a minute on two cores.
REPORT ?= out/report
SUPERCAV ?= $(BUILD)/apps/supercav
# A run tracks when it does not diverge and max |z - z_ref| stays below this (m).
TRACKING_LIMIT ?= 0.05
BOUNDARY_SEEDS ?= --seeds 20 --stable-fraction 0.9 --max-z-error $(TRACKING_LIMIT)
# $(call boundary,path,arguments): `supercav boundary arguments --json` into
# $(REPORT)/path.json, with its arguments and messages beside it. Exit code 2
# means the bracket does not bracket, which is a result the report states; any
# other failure stops make.
boundary = echo '$(2)' > $(REPORT)/$(1).args; \
	$(SUPERCAV) boundary $(2) --json > $(REPORT)/$(1).json 2> $(REPORT)/$(1).err; \
	rc=$$?; [ $$rc -eq 0 ] || [ $$rc -eq 2 ] || { cat $(REPORT)/$(1).err; exit $$rc; }

.PHONY: report
report: build
	rm -rf $(REPORT)
	mkdir -p $(REPORT)/studies $(REPORT)/trajectories $(REPORT)/boundaries $(REPORT)/loop
	for study in studies/*.toml; do \
	  $(SUPERCAV) sweep $$study --out $(REPORT)/studies/$$(basename $$study .toml) || exit 1; done
	for scenario in paper no_noise high_noise slow_noise; do \
	  $(SUPERCAV) simulate scenarios/$$scenario.toml --out $(REPORT)/trajectories/$$scenario > /dev/null || exit 1; done
	for controller in feedback_linearizing receding_horizon; do \
	  $(SUPERCAV) simulate scenarios/constrained.toml --set controller.type=$$controller \
	    --out $(REPORT)/trajectories/constrained_$$controller > /dev/null || exit 1; done
	for amplitude in 15 18 20; do \
	  $(SUPERCAV) simulate --set maneuver.amplitude=$$amplitude \
	    --out $(REPORT)/trajectories/amplitude_$$amplitude > /dev/null || exit 1; done
	@$(call boundary,boundaries/actuator_bandwidth,--key actuator.bandwidth --from 40 --to 400 $(BOUNDARY_SEEDS))
	@$(call boundary,loop/actuator_bandwidth_no_noise,scenarios/no_noise.toml --key actuator.bandwidth \
	  --from 100 --to 200 --tol 0.05 --max-z-error $(TRACKING_LIMIT))
	@$(call boundary,boundaries/delay_error_positive,--key controller.delay_error --from 0 --to 0.5 $(BOUNDARY_SEEDS))
	@$(call boundary,boundaries/delay_error_negative,--key controller.delay_error --from 0 --to -0.5 $(BOUNDARY_SEEDS))
	MPLBACKEND=Agg $(PYTHON) -m supercav.report $(REPORT) --out $(REPORT)/report.md \
	  --publish docs/results.md --max-z-error $(TRACKING_LIMIT)
