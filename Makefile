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
FUZZ_CI_SECONDS ?= 15
ASAN_CMAKE = cmake -S . -B $(ASAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" -DCMAKE_CXX_COMPILER=clang++-14 -DLFD_SANITIZE=address,undefined -DLFD_FUZZ=ON -DLFD_BUILD_BENCHMARKS=OFF

# The sanitizer half CI runs (docs/reliability.md): the parsers' and converters' suites, the
# fuzz regression replay and every fuzz target briefly; the emulator's and CLI's slow suites
# run under the sanitizers only in `make test-asan`.
ASAN_FAST_TARGETS = fuzz_targets fuzz_regression_test layering_test util_test geometry_test display_test \
	capture_test calibrate_test scene_test lightfield_test retarget_test transmit_test cluster_test interact_test gl_test \
	serve_test
ASAN_FAST_TESTS = ^((util|geometry|display|capture|scene|lightfield|retarget|transmit|cluster|interact|fuzz|architecture)/|calibrate/(ModuleFit|PhotoManifest)|gl/(Gl(Stream|Replay|CoreState)|ShaderDraws)|serve/(Viewer\.(ServesThePage|RefusesBad|Garbage)|ViewerOptions))
ASAN_SLOW_TESTS = PlainConversion.ScreenPlane|PlainConversion.TableAndOnTheFly|UsageMasks.NodesUseFewer|AllInFocus.RecoversTexturedPlanes|AllInFocus.KeepsTheOcclusionEdge|AllInFocus.SameInputGivesBitIdentical
ASAN_ENV = ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/lsan.supp

.PHONY: all deps configure build test demo bench clean test-asan test-asan-fast fuzz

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
	$(ASAN_ENV) ctest --test-dir $(ASAN_DIR) --output-on-failure -j$(JOBS) --timeout 3600

test-asan-fast: deps
	$(ASAN_CMAKE)
	cmake --build $(ASAN_DIR) -j$(JOBS) --target $(ASAN_FAST_TARGETS)
	$(ASAN_ENV) ctest --test-dir $(ASAN_DIR) --output-on-failure -j$(JOBS) --timeout 900 \
	  -R '$(ASAN_FAST_TESTS)' -E '$(ASAN_SLOW_TESTS)'
	FUZZ_SEED=1 FUZZ_SKIP=opencv_calibration bash scripts/fuzz.sh $(ASAN_DIR)/fuzz $(FUZZ_CI_SECONDS)

fuzz: deps
	$(ASAN_CMAKE)
	cmake --build $(ASAN_DIR) -j$(JOBS) --target fuzz_targets
	bash scripts/fuzz.sh $(ASAN_DIR)/fuzz $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD_DIR) $(ASAN_DIR) out
