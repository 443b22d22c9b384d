#!/usr/bin/env bash
# The sanitizer job (issue 17): an AddressSanitizer + UndefinedBehaviorSanitizer build in
# ./build-asan and the whole ctest suite in it. A second CI job, not part of .ci/run (which stays
# fast); docs/reliability.md has how long it takes and what it found. Needs the packages of
# scripts/setup.sh (run that first on a fresh machine).
#
# Usage: scripts/sanitize.sh [extra ctest arguments, e.g. -R fuzz]
#   BUILD_DIR (default build-asan), JOBS (default: all cores)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${BUILD_DIR:-build-asan}"
jobs="${JOBS:-$(nproc)}"
start=$(date +%s)

# -O1: fast enough for the physics tests, precise enough stacks. Any UB stops the test that hit it.
flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
export CCACHE_BASEDIR="$PWD"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" -DCMAKE_MODULE_LINKER_FLAGS="$flags" \
  -DMOLTEN_BUILD_BENCH=OFF -DPython_EXECUTABLE=/usr/bin/python3
cmake --build "$build" -j"$jobs"
built=$(date +%s)

export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Subprocess limits inside the CLI regression checks (check_volcano_lava_sph.py) scale with it.
export MOLTEN_TEST_TIMEOUT_SCALE="${MOLTEN_TEST_TIMEOUT_SCALE:-4}"
status=0
# Our own executables link the ASan runtime; leaks are reported too.
ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:check_initialization_order=1" \
  ctest --test-dir "$build" --output-on-failure -j"$jobs" -LE "^(python|blender)$" "$@" || status=1
# /usr/bin/python3 and Blender load our instrumented module into an uninstrumented process: the
# ASan runtime must be loaded first (LD_PRELOAD), and the interpreters' own allocations, freed or
# not at exit, are not ours to report (detect_leaks=0). python3 itself does not link libstdc++:
# unless it is preloaded too, ASan finds no __cxa_throw to forward to and the first C++
# exception (a pybind11 error the tests expect) ends in "CHECK failed: real___cxa_throw".
preload="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libstdc++.so)"
LD_PRELOAD="$preload" ASAN_OPTIONS="detect_leaks=0" \
  ctest --test-dir "$build" --output-on-failure -j"$jobs" -L "^(python|blender)$" "$@" || status=1

end=$(date +%s)
echo "sanitize: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s; $([ $status -eq 0 ] && echo passed || echo FAILED)"
exit $status
