# asperity: the entry points a user and CI need. Every target installs the
# Debian dependencies first (idempotent, quick when all are present).
JOBS ?= 2
DEMO_ARCHIVE := /usr/share/doc/libcgal-dev/data.tar.gz
DEMO_MEMBER := data/meshes/ChineseDragon-10kv.off
SOURCES := $(shell git ls-files '*.h' '*.cpp' 2>/dev/null)

.PHONY: all deps build build-ci test demo bench format format-check clean

all: build

deps:
	@scripts/install-deps

build: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS)

build-ci: deps
	cmake --preset ci >/dev/null
	cmake --build --preset ci -j $(JOBS)

# The whole suite, built with ASan + UBSan and warnings as errors.
test: build-ci
	ctest --preset ci -j $(JOBS)

demo: build
	@mkdir -p out
	@tar -xzf $(DEMO_ARCHIVE) -O $(DEMO_MEMBER) > out/.dragon.off.tmp && mv out/.dragon.off.tmp out/chinese_dragon_10k.off
	build/bin/asperity roughness out/chinese_dragon_10k.off -o out/chinese_dragon_roughness.ply \
	  --csv out/chinese_dragon_roughness.csv --json out/chinese_dragon_roughness.json
	@echo
	@echo "Demo outputs in out/:"
	@ls -l out/chinese_dragon_roughness.*
	@echo "View: meshlab out/chinese_dragon_roughness.ply (vertex colours; Render > Color > Per Vertex),"
	@echo "      CloudCompare or ParaView (colour by the 'roughness' scalar field)."

bench: build
	bench/run_benchmarks.sh

format:
	clang-format -i $(SOURCES)

format-check:
	clang-format --dry-run --Werror $(SOURCES)

clean:
	rm -rf build build-ci build-dev out
