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
	$(BUILD)/apps/supercav simulate --out out/paper
	MPLBACKEND=Agg $(PYTHON) -m supercav.plot out/paper

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j 2

bench: build
	$(BUILD)/bench/supercav_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

clean:
	rm -rf $(BUILD) out
