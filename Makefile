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

.PHONY: all deps configure build run test bench format format-check clean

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

bench: build
	ctest --test-dir $(BUILD_DIR) -L bench --output-on-failure

format: deps
	clang-format -i $(SOURCES)

format-check: deps
	clang-format --dry-run --Werror $(SOURCES)

clean:
	rm -rf $(BUILD_DIR)
