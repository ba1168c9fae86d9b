# asperity: the entry points a user and CI need. Every target installs the
# Debian dependencies first (idempotent, quick when all are present).
JOBS ?= 2
DEMO_ARCHIVE := /usr/share/doc/libcgal-dev/data.tar.gz
DEMO_MEMBER := data/meshes/ChineseDragon-10kv.off
SOURCES := $(shell git ls-files '*.h' '*.cpp' 2>/dev/null)

.PHONY: all deps build build-ci build-dev test test-debug test-python demo python bench fuzz \
	format format-check clean

all: build

deps:
	@scripts/install-deps

build: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS)

build-ci: deps
	cmake --preset ci >/dev/null
	cmake --build --preset ci -j $(JOBS)

build-dev: deps
	cmake --preset dev >/dev/null
	cmake --build --preset dev -j $(JOBS)

# The whole suite in an optimised build with warnings as errors (the `ci` preset: -O2, a unity
# build), then the Python module's tests (Debian's python3) and a project built against the
# installed asperity. The same suite under ASan + UBSan is `make test-debug`; CI runs both.
test: build-ci
	ctest --preset ci -j $(JOBS)
	cd build-ci && ASPERITY_CLI=$(CURDIR)/build-ci/bin/asperity PYTHONPATH=$(CURDIR)/build-ci/python \
	  /usr/bin/python3 -m pytest -q -p no:cacheprovider $(CURDIR)/python/tests
	scripts/check-install build-ci

# The release CLI and the Python module (build/python/asperity), for Debian's python3.
python: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS) --target asperity_cli asperity_python

test-python: python
	cd build && ASPERITY_CLI=$(CURDIR)/build/bin/asperity PYTHONPATH=$(CURDIR)/build/python \
	  /usr/bin/python3 -m pytest -q -p no:cacheprovider $(CURDIR)/python/tests
	scripts/check-install build

# The whole suite again in a Debug build with ASan + UBSan (the `dev` preset): Eigen's size
# and index assertions are on there; -O1 so that Eigen's expression templates are inlined
# (at -O0 the suite would take hours), which keeps every assertion. Then the Python tests on
# the instrumented module: Debian's python3 with the sanitizer runtimes preloaded, which an
# instrumented extension needs (they must come first in the process).
SAN_PRELOAD = $(shell $(CXX) -print-file-name=libasan.so) $(shell $(CXX) -print-file-name=libubsan.so)
test-debug: build-dev
	ctest --preset dev -j $(JOBS)
	cd build-dev && LD_PRELOAD="$(SAN_PRELOAD)" ASAN_OPTIONS=detect_leaks=0 \
	  ASPERITY_CLI=$(CURDIR)/build-dev/bin/asperity PYTHONPATH=$(CURDIR)/build-dev/python \
	  /usr/bin/python3 -m pytest -q -p no:cacheprovider $(CURDIR)/python/tests

# Builds only the CLI (not the tests or the benchmarks), then maps and renders the demo mesh.
demo: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS) --target asperity_cli
	@mkdir -p out
	@tar -xzf $(DEMO_ARCHIVE) -O $(DEMO_MEMBER) > out/.dragon.off.tmp && mv out/.dragon.off.tmp out/chinese_dragon_10k.off
	build/bin/asperity roughness out/chinese_dragon_10k.off -o out/chinese_dragon_roughness.ply \
	  --csv out/chinese_dragon_roughness.csv --json out/chinese_dragon_roughness.json \
	  --vtk out/chinese_dragon_roughness.vtk
	build/bin/asperity render out/chinese_dragon_10k.off -o out/chinese_dragon_roughness.png \
	  --view front,iso --size 1200x620
	build/bin/asperity report out/chinese_dragon_roughness.ply -o out/chinese_dragon_report.html
	@echo
	@echo "Demo outputs in out/:"
	@ls -l out/chinese_dragon_roughness.* out/chinese_dragon_report.html
	@echo "Picture: out/chinese_dragon_roughness.png (the map, front and iso views, colour bar)."
	@echo "Report:  out/chinese_dragon_report.html (open it in a browser: 3-D view, histogram, statistics)."
	@echo "Mesh:    meshlab out/chinese_dragon_roughness.ply (vertex colours; Render > Color > Per Vertex),"
	@echo "         CloudCompare (scalar field 'roughness'); ParaView: out/chinese_dragon_roughness.vtk"
	@echo "         (point data 'roughness'; ParaView's PLY reader drops every field)."

bench: build
	bench/run_benchmarks.sh

# libFuzzer (clang, ASan + UBSan) for FUZZ_SECONDS each on the mesh decoder and on the mesh
# readers, seeded with the checked-in corpus fuzz/corpus/ (fuzz/corpus/README.md: the test
# files, streams of every mode and the minimised input of each finding); a crash or sanitizer
# finding fails the target and leaves the input in build-fuzz/. The corpora grow across runs
# in build-fuzz/corpus and build-fuzz/corpus-read (the seeds stay read-only).
FUZZ_SECONDS ?= 60
fuzz: deps
	CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DASPERITY_FUZZ=ON \
	  -DASPERITY_SANITIZE=ON -DASPERITY_WITH_OPENMP=OFF -DASPERITY_BUILD_TESTS=OFF \
	  -DASPERITY_BUILD_BENCHMARKS=OFF >/dev/null
	cmake --build build-fuzz -j $(JOBS) --target asperity_decode_fuzzer asperity_read_fuzzer
	@mkdir -p build-fuzz/corpus build-fuzz/corpus-read
	cd build-fuzz && bin/asperity_decode_fuzzer -max_total_time=$(FUZZ_SECONDS) -max_len=4096 \
	  -print_final_stats=1 corpus $(CURDIR)/fuzz/corpus/decode
	cd build-fuzz && bin/asperity_read_fuzzer -max_total_time=$(FUZZ_SECONDS) -max_len=4096 \
	  -print_final_stats=1 corpus-read $(CURDIR)/fuzz/corpus/read

format:
	clang-format -i $(SOURCES)

format-check:
	clang-format --dry-run --Werror $(SOURCES)

clean:
	rm -rf build build-ci build-dev build-fuzz build-pip out
