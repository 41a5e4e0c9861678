# skelnav: the two commands of the README, and the rest.
#   make        install what is missing, build Release into build/
#   make demo   ... then run the whole pipeline on a generated colon phantom
#   make test   ... then run the whole test suite through CTest
#   make bench  ... then run the benchmarks against peers (results in docs/)
#   make fuzz   ... fuzz every reader with libFuzzer, FUZZ_SECONDS each (clang build in build-fuzz/)
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?=
FUZZ_RUNS ?=
FUZZ_SEED ?=
FUZZ_FRESH ?=

.PHONY: all deps configure build demo test bench fuzz clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	@bash scripts/demo.sh $(BUILD_DIR)

test: build
	@ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

bench: build
	@bash bench/run.sh $(BUILD_DIR)

fuzz: deps
	@JOBS=$(JOBS) FUZZ_RUNS=$(FUZZ_RUNS) FUZZ_SEED=$(FUZZ_SEED) FUZZ_FRESH=$(FUZZ_FRESH) bash scripts/fuzz.sh build-fuzz $(FUZZ_SECONDS) $(FUZZ_TARGETS)

clean:
	rm -rf $(BUILD_DIR)
