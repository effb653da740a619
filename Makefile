# The two commands of the README. Everything else is CMake (see CMakePresets.json).
JOBS ?= $(shell nproc)

.PHONY: all deps build demo test test-unit test-sanitize bench clean

all: build

deps:
	@scripts/install-deps

build: deps
	@cmake --preset release >/dev/null
	@cmake --build --preset release -j $(JOBS)

demo: build
	@build/bin/mineloop run scenarios/default.yaml -o out/default
	@echo "demo: output written to out/default (open out/default/report.md: the figures are in out/default/figures/)"

# The unit tests run once, under ASan + UBSan; every other test on the Release build of the CLI.
test: test-sanitize
	@cmake --preset release >/dev/null
	@cmake --build --preset release -j $(JOBS) --target mineloop mineloop_bench
	@ctest --preset integration -j $(JOBS)

test-unit: build
	@ctest --preset release -L unit -j $(JOBS)

test-sanitize: deps
	@cmake --preset sanitize >/dev/null
	@cmake --build --preset sanitize -j $(JOBS) --target mineloop_tests
	@ctest --preset sanitize -j $(JOBS)

bench: build
	@build/bin/mineloop_bench

clean:
	rm -rf build build-debug build-sanitize out
