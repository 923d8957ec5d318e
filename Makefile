# tactex front door: `make demo` and `make test` each install dependencies, configure,
# build on 2 cores and run.
BUILD_DIR ?= build
JOBS ?= 2
BUILD_TYPE ?= Release
# Warnings are errors in CI only (STYLE.md).
WERROR := $(if $(CI),ON,OFF)
TACTEX := $(BUILD_DIR)/apps/tactex/tactex

.PHONY: all deps configure build test demo bench clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) \
	  -DTACTEX_BUILD_TESTS=ON -DTACTEX_BUILD_BENCHMARKS=ON -DTACTEX_WERROR=$(WERROR) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

demo: build
	@$(TACTEX) episode --object can --strategy rrg-goal --uncertainty high --seed 1

bench: build
	@$(BUILD_DIR)/benchmarks/tactex_benchmarks

clean:
	@rm -rf $(BUILD_DIR)
