# A thin wrapper over CMake for the two quick-start commands (`make run`, `make test`) and the
# chores around them. CMake is the build system; everything here can be done with cmake/ctest.

BUILD_DIR     ?= build
BUILD_TYPE    ?= Release
DEFAULT_SCENE ?= cases/indentation/indentation_small.prm
JOBS          ?= $(shell nproc)
TEST_JOBS     ?= 2

# Project sources checked by clang-format (build folders and third-party code excluded).
SOURCE_DIRS   := particles continuum coupling cases tests
SOURCES        = $(shell find $(SOURCE_DIRS) -type f \( -name '*.h' -o -name '*.cc' \) | sort)

.PHONY: all deps configure build run test bench format format-check clean sanitize-build test-sanitize fuzz test-dealii-debug

all: build

deps:
	scripts/install-deps

configure: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)

build: configure
	cmake --build $(BUILD_DIR) -j$(JOBS)

run: build
	$(BUILD_DIR)/cellmech run $(DEFAULT_SCENE)

# Tests run side by side (-j$(TEST_JOBS)), so each runs on one OpenMP thread unless it asks for
# more itself (the thread-count determinism tests do): two tests each spinning two threads on two
# cores slow each other down by orders of magnitude.
test: build
	OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive ctest --test-dir $(BUILD_DIR) -L 'unit|regression' --output-on-failure -j$(TEST_JOBS)

# The unit tests once more, built with AddressSanitizer + UndefinedBehaviorSanitizer in their own
# folder (docs/reliability.md). Every report is fatal; the suppressions name library reports only.
SANITIZE_DIR  ?= build-sanitize
SANITIZER_ENV  = ASAN_OPTIONS=detect_leaks=1:suppressions=$(CURDIR)/tests/sanitizer/asan.supp \
                 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizer/lsan.supp:print_suppressions=0 \
                 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:suppressions=$(CURDIR)/tests/sanitizer/ubsan.supp

sanitize-build: deps
	cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE='-O1 -g1' -DCELLMECH_SANITIZE=ON
	# gtest_discover_tests lists each test binary's tests as it is linked; the libraries' exit-time
	# leaks are judged in the tests (with the suppressions), not in that listing.
	ASAN_OPTIONS=detect_leaks=0 cmake --build $(SANITIZE_DIR) -j$(JOBS)

test-sanitize: sanitize-build
	$(SANITIZER_ENV) OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive ctest --test-dir $(SANITIZE_DIR) -L unit --output-on-failure -j$(TEST_JOBS)

# The long fuzz run of the scene and sweep readers (docs/reliability.md), in the sanitizer build.
fuzz: sanitize-build
	$(SANITIZER_ENV) OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive ctest --test-dir $(SANITIZE_DIR) -L fuzz --output-on-failure

# The continuum tests linked against deal.II's Debug library, its Assert()s on (docs/reliability.md).
DEALII_DEBUG_DIR ?= build-dealii-debug
test-dealii-debug: deps
	cmake -S . -B $(DEALII_DEBUG_DIR) -DCMAKE_BUILD_TYPE=DealiiDebug -DCMAKE_CXX_FLAGS_DEALIIDEBUG=-O2 -DCELLMECH_DEALII_DEBUG=ON
	cmake --build $(DEALII_DEBUG_DIR) -j$(JOBS) --target test_continuum
	OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive ctest --test-dir $(DEALII_DEBUG_DIR) -R '^Continuum' --output-on-failure -j$(TEST_JOBS)

bench: build
	ctest --test-dir $(BUILD_DIR) -L bench --output-on-failure

format: deps
	clang-format -i $(SOURCES)

format-check: deps
	clang-format --dry-run --Werror $(SOURCES)

clean:
	rm -rf $(BUILD_DIR)
