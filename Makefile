# lfd: the two set-up commands are `make demo` and `make test` (README). Both install the
# Debian packages they need (scripts/install-deps.sh, idempotent), configure and build.
BUILD_DIR ?= build
JOBS ?= 2
BUILD_TYPE ?= Release
CMAKE_FLAGS ?=
DEMO_OUT ?= out/demo

# The sanitizer and fuzz builds (docs/reliability.md) share one folder: clang, AddressSanitizer
# and UBSan, libFuzzer coverage instrumentation.
ASAN_DIR ?= build-asan
FUZZ_SECONDS ?= 60
ASAN_CMAKE = cmake -S . -B $(ASAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" -DCMAKE_CXX_COMPILER=clang++-14 -DLFD_SANITIZE=address,undefined -DLFD_FUZZ=ON -DLFD_BUILD_BENCHMARKS=OFF

.PHONY: all deps configure build test demo bench clean test-asan fuzz

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD_DIR) -j$(JOBS)

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j$(JOBS)

demo: build
	$(BUILD_DIR)/lfd demo --out $(DEMO_OUT)

bench: build
	@for b in $(BUILD_DIR)/bench/*_bench; do echo "== $$b"; $$b; done

test-asan: deps
	$(ASAN_CMAKE)
	cmake --build $(ASAN_DIR) -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/lsan.supp \
	  ctest --test-dir $(ASAN_DIR) --output-on-failure -j$(JOBS) --timeout 900

fuzz: deps
	$(ASAN_CMAKE)
	cmake --build $(ASAN_DIR) -j$(JOBS) --target fuzz_targets
	bash scripts/fuzz.sh $(ASAN_DIR)/fuzz $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD_DIR) $(ASAN_DIR) out
