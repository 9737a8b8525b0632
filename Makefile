# supercav: the two everyday commands are `make run` and `make test`.
BUILD ?= build
# Debian's interpreter: its numpy, pandas, matplotlib and dask are the ones installed.
PYTHON ?= /usr/bin/python3
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=$(PYTHON)
# The build assembles the whole Python package (sources and extension) here.
export PYTHONPATH := $(CURDIR)/$(BUILD)/python$(if $(PYTHONPATH),:$(PYTHONPATH))

.PHONY: all deps configure build run test bench clean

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
	rm -rf $(BUILD) out

# `make report`: every study in studies/, the boundary searches and the
# trajectories for the overlays, then out/report/report.md and the committed copy
# docs/results.md (with their figure folders). About a minute on two cores.
REPORT ?= out/report
SUPERCAV ?= $(BUILD)/apps/supercav
# A run tracks when it does not diverge and max |z - z_ref| stays below this (m).
TRACKING_LIMIT ?= 0.05
BOUNDARY_SEEDS ?= --seeds 20 --stable-fraction 0.9 --max-z-error $(TRACKING_LIMIT)
# $(call boundary,name,arguments): exit code 2 means the bracket does not
# bracket, which is a result the report states; any other failure stops make.
boundary = echo '$(2) $(BOUNDARY_SEEDS)' > $(REPORT)/boundaries/$(1).args; \
	$(SUPERCAV) boundary $(2) $(BOUNDARY_SEEDS) --json > $(REPORT)/boundaries/$(1).json 2> $(REPORT)/boundaries/$(1).err; \
	rc=$$?; [ $$rc -eq 0 ] || [ $$rc -eq 2 ] || { cat $(REPORT)/boundaries/$(1).err; exit $$rc; }

.PHONY: report
report: build
	rm -rf $(REPORT)
	mkdir -p $(REPORT)/studies $(REPORT)/trajectories $(REPORT)/boundaries
	for study in studies/*.toml; do \
	  $(SUPERCAV) sweep $$study --out $(REPORT)/studies/$$(basename $$study .toml) || exit 1; done
	for scenario in paper no_noise high_noise slow_noise; do \
	  $(SUPERCAV) simulate scenarios/$$scenario.toml --out $(REPORT)/trajectories/$$scenario > /dev/null || exit 1; done
	for amplitude in 15 18 20; do \
	  $(SUPERCAV) simulate --set maneuver.amplitude=$$amplitude \
	    --out $(REPORT)/trajectories/amplitude_$$amplitude > /dev/null || exit 1; done
	@$(call boundary,actuator_bandwidth,--key actuator.bandwidth --from 40 --to 200)
	@$(call boundary,delay_error_positive,--key controller.delay_error --from 0 --to 0.5)
	@$(call boundary,delay_error_negative,--key controller.delay_error --from 0 --to -0.5)
	MPLBACKEND=Agg $(PYTHON) -m supercav.report $(REPORT) --out $(REPORT)/report.md \
	  --publish docs/results.md --max-z-error $(TRACKING_LIMIT)
