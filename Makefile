# asperity: the entry points a user and CI need. Every target installs the
# Debian dependencies first (idempotent, quick when all are present).
JOBS ?= 2
DEMO_ARCHIVE := /usr/share/doc/libcgal-dev/data.tar.gz
DEMO_MEMBER := data/meshes/ChineseDragon-10kv.off
SOURCES := $(shell git ls-files '*.h' '*.cpp' 2>/dev/null)

.PHONY: all deps build build-ci test demo bench fuzz format format-check clean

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

# libFuzzer on the mesh decoder (clang, ASan + UBSan) for FUZZ_SECONDS, seeded with streams
# of every mode; a crash or sanitizer finding fails the target and leaves the input in
# build-fuzz/. The corpus grows across runs in build-fuzz/corpus.
FUZZ_SECONDS ?= 60
fuzz: deps
	CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DASPERITY_FUZZ=ON \
	  -DASPERITY_SANITIZE=ON -DASPERITY_WITH_OPENMP=OFF -DASPERITY_BUILD_TESTS=OFF \
	  -DASPERITY_BUILD_BENCHMARKS=OFF >/dev/null
	cmake --build build-fuzz -j $(JOBS) --target asperity_decode_fuzzer asperity_cli
	@mkdir -p build-fuzz/seeds build-fuzz/corpus
	build-fuzz/bin/asperity compress tests/data/tetra_ascii.stl -o build-fuzz/seeds/tetra.asp --quiet
	build-fuzz/bin/asperity compress tests/data/obj_forms.obj -o build-fuzz/seeds/obj_forms.asp --bits 8 --quiet
	build-fuzz/bin/asperity compress tests/data/int_coords.ply -o build-fuzz/seeds/two_level.asp --mode two-level --quiet
	build-fuzz/bin/asperity compress tests/data/normals.off -o build-fuzz/seeds/continuous.asp --mode continuous --predictor previous --quiet
	cd build-fuzz && bin/asperity_decode_fuzzer -max_total_time=$(FUZZ_SECONDS) -max_len=4096 \
	  -print_final_stats=1 corpus seeds

format:
	clang-format -i $(SOURCES)

format-check:
	clang-format --dry-run --Werror $(SOURCES)

clean:
	rm -rf build build-ci build-dev build-fuzz out
