# HSC Trainer — the commands a new user runs (as root on Debian 12). See README.md.
#
#   make demo    install dependencies, build the programs, run the main job
#   make test    install dependencies, build, run the whole test suite, then the ASan/UBSan run

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c

BUILD_DIR ?= build/release
ASAN_DIR  ?= build/asan
LINT_DIR  ?= build/lint
DEMO_DIR  ?= out/demo
JOBS      ?= $(shell nproc)
CTEST_ARGS ?=

CMAKE_CONFIGURE = cmake -S . -G Ninja -Wno-dev --log-level=WARNING

SOURCES = $(shell if [ -d .git ]; then git ls-files --cached --others --exclude-standard '*.cpp' '*.hpp' '*.h'; \
                  else find app core device ui storage protocols tests -name '*.[ch]pp'; fi)

.PHONY: all deps configure build programs test unit-test sanitize demo format format-check lint clean help

all: build

help:
	@sed -n '1,7p' Makefile

deps:
	@tools/install-deps.sh debian-packages.txt

$(BUILD_DIR)/build.ninja:
	$(CMAKE_CONFIGURE) -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo

configure: deps $(BUILD_DIR)/build.ninja

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# hsc and nact3d-device only: the demo needs no test or benchmark (`make test` builds those later
# in the same tree, reusing these objects).
programs: configure
	cmake --build $(BUILD_DIR) -j $(JOBS) --target hsc_programs

# The whole suite in the release build, then the same suite under ASan + UBSan.
test: deps format-check build lint
	ctest --test-dir $(BUILD_DIR) -j $(JOBS) --output-on-failure --timeout 300 $(CTEST_ARGS)
	$(MAKE) --no-print-directory sanitize

unit-test: build
	ctest --test-dir $(BUILD_DIR) -j $(JOBS) --output-on-failure $(CTEST_ARGS)

$(ASAN_DIR)/build.ninja:
	$(CMAKE_CONFIGURE) -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHSC_SANITIZE=ON

sanitize: deps $(ASAN_DIR)/build.ninja
	cmake --build $(ASAN_DIR) -j $(JOBS)
	ctest --test-dir $(ASAN_DIR) -j $(JOBS) --output-on-failure --timeout 600 $(CTEST_ARGS)

demo: programs
	@tools/demo.sh $(BUILD_DIR) $(DEMO_DIR)

format:
	clang-format -i $(SOURCES)

format-check: deps
	@clang-format --dry-run --Werror $(SOURCES) && echo "format-check: $(words $(SOURCES)) files formatted"

# cppcheck reads every source as its own translation unit: the lint tree is configured without
# unity batches (only the generated IDL headers are built in it).
$(LINT_DIR)/build.ninja:
	$(CMAKE_CONFIGURE) -B $(LINT_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHSC_UNITY_BUILD=OFF

lint: deps $(LINT_DIR)/build.ninja
	cmake --build $(LINT_DIR) --target hsc_device_idl_sources
	cppcheck --project=$(LINT_DIR)/compile_commands.json --enable=warning,performance,portability \
	  --library=googletest --library=posix --inline-suppr --error-exitcode=1 --quiet -i$(LINT_DIR) --suppress='*:/usr/*'

clean:
	rm -rf build out
