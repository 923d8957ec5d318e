# tactex front door: `make demo` and `make test` each install dependencies, configure,
# build on 2 cores and run.
BUILD_DIR ?= build
JOBS ?= 2
BUILD_TYPE ?= Release
# Warnings are errors in CI only (STYLE.md).
WERROR := $(if $(CI),ON,OFF)
TACTEX := $(BUILD_DIR)/apps/tactex/tactex
# Sanitized unit tests (`make test-sanitize`) and fuzzers (`make fuzz`) build apart.
SANITIZE_DIR ?= build-sanitize
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60
# The sanitized build's debug information: line tables (-g1) are what the sanitizers' stack
# traces print, and compile about a fifth faster than -g, with objects half the size to link
# (docs/performance.md). SANITIZE_DEBUG=-g for a build to step through in gdb.
SANITIZE_DEBUG ?= -g1
# Under the sanitizers: every test but the long statistical runs that
# tests/sanitizer/skip.txt lists, with the reason for each.
SANITIZE_SKIP := $(shell grep -v -e '^\#' -e '^$$' tests/sanitizer/skip.txt | paste -sd'|')

.PHONY: all deps deps-demo configure build test test-sanitize fuzz demo bench clean

all: build

deps:
	@bash scripts/install-deps.sh

# What the library and the CLI need, without the tests' packages (Chromium, GoogleTest, ...).
deps-demo:
	@bash scripts/install-deps.sh --demo

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) \
	  -DTACTEX_BUILD_TESTS=ON -DTACTEX_BUILD_BENCHMARKS=ON -DTACTEX_WERROR=$(WERROR) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# ASan + UBSan (no recovery) over the library, the unit tests and the CLI tests, Debug at -O1
# with line tables only (SANITIZE_DEBUG above).
# LeakSanitizer reports leaks at exit; the suppressions (MuJoCo, system libraries) are in
# tests/sanitizer/lsan.supp with the reason for each.
test-sanitize: deps
	@cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=Debug \
	  -DCMAKE_CXX_FLAGS_DEBUG="$(SANITIZE_DEBUG) -O1" \
	  -DTACTEX_SANITIZE=ON -DTACTEX_BUILD_TESTS=ON -DTACTEX_BUILD_BENCHMARKS=OFF \
	  -DTACTEX_WERROR=$(WERROR) >/dev/null
	@# The test binaries alone: every test of the CLI binary is left out here (skip.txt), so a
	@# sanitized CLI would be built and never run.
	@cmake --build $(SANITIZE_DIR) -j $(JOBS) --target tactex_test_binaries
	@cd $(SANITIZE_DIR) && \
	  ASAN_OPTIONS=halt_on_error=1:detect_leaks=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizer/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS) -E '$(SANITIZE_SKIP)'

# libFuzzer targets of tests/fuzz, built with clang (ASan + UBSan) and run FUZZ_SECONDS each.
fuzz:
	@bash scripts/install-deps.sh
	@bash scripts/install-deps.sh --fuzz
	@cmake -S . -B $(FUZZ_DIR) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
	  -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" -DTACTEX_FUZZ=ON -DTACTEX_BUILD_TESTS=OFF \
	  -DTACTEX_BUILD_BENCHMARKS=OFF >/dev/null
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target object_yaml_fuzzer mesh_obj_fuzzer \
	  mesh_stl_fuzzer mesh_ply_fuzzer cli_options_fuzzer results_file_fuzzer \
	  object_load_fuzzer results_report_fuzzer
	@bash scripts/run-fuzz.sh $(FUZZ_DIR) $(FUZZ_SECONDS)

# The demo installs what the CLI needs and builds the CLI alone, not every test and benchmark.
# A build folder that `make test` configured is kept as it is; a new one is configured without
# the tests and benchmarks, whose packages the demo does not install (`make test` turns them
# on in the same folder and reuses the library's objects).
demo: deps-demo
	@test -f $(BUILD_DIR)/CMakeCache.txt || cmake -S . -B $(BUILD_DIR) \
	  -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DTACTEX_BUILD_TESTS=OFF -DTACTEX_BUILD_BENCHMARKS=OFF \
	  -DTACTEX_WERROR=$(WERROR) >/dev/null
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target tactex_cli
	@$(TACTEX) episode --object can --strategy rrg-goal --uncertainty high --seed 1

bench: build
	@$(BUILD_DIR)/benchmarks/tactex_benchmarks

clean:
	@rm -rf $(BUILD_DIR) $(SANITIZE_DIR) $(FUZZ_DIR)
