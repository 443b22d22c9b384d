#!/usr/bin/env bash
# Fuzzes the scene parser (tests/fuzz/fuzz_scene.cpp, the entry point of `molten validate`) with
# libFuzzer under ASan + UBSan: Debian's clang builds the libraries it needs into ./build-fuzz.
# Without clang, the gcc mutation driver does the same job under scripts/sanitize.sh's build:
#   build-asan/tests/fuzz_scene_driver --runs 1000000 --max-depth 200 scenes
# New corpus entries go to build-fuzz/corpus, crashes to build-fuzz/findings (docs/reliability.md).
#
# Usage: scripts/fuzz.sh [libFuzzer options], default -runs=1000000 -seed=1
set -euo pipefail
cd "$(dirname "$0")/.."
build="${BUILD_DIR:-build-fuzz}"
command -v clang++ >/dev/null || { echo "fuzz: needs clang (apt-get install clang)" >&2; exit 2; }

flags="-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
export CCACHE_BASEDIR="$PWD"
# Only the scene layer and below are needed: no Python module, benchmarks or OpenVDB.
# CC/CXX, not CMAKE_*_COMPILER: on a configured build dir those wipe the cache and rebuild all.
CC=clang CXX=clang++ cmake -S . -B "$build" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DMOLTEN_LIBFUZZER=ON -DMOLTEN_WITH_PYTHON=OFF -DMOLTEN_BUILD_BENCH=OFF -DMOLTEN_WITH_OPENVDB=OFF
cmake --build "$build" -j"${JOBS:-$(nproc)}" --target fuzz_scene_libfuzzer

mkdir -p "$build/corpus" "$build/findings"
# -max_len: scenes/ also holds a 37 KB height map, which would set the limit otherwise.
[ $# -gt 0 ] || set -- -runs=1000000 -seed=1 -max_len=8192
# Values nested up to this deep (the parser refuses beyond 64 levels).
export MOLTEN_FUZZ_MAX_DEPTH="${MOLTEN_FUZZ_MAX_DEPTH:-100000}"
# Exceptions to count rather than report (none open: tests/fuzz/findings/ lists the fixed ones).
export MOLTEN_FUZZ_KNOWN_EXCEPTION="${MOLTEN_FUZZ_KNOWN_EXCEPTION-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export ASAN_OPTIONS="detect_leaks=1"
"$build/tests/fuzz_scene_libfuzzer" -artifact_prefix="$build/findings/" -print_final_stats=1 "$@" \
  "$build/corpus" scenes
