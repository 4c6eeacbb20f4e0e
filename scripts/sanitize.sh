#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer: builds build-sanitize/
# with -DGRASPVS_SANITIZE=address,undefined (-O1) and runs the tests there.
#
#   scripts/sanitize.sh            the LibTorch-free suite (graspvs_core_tests), as CI runs it
#   scripts/sanitize.sh --all      every test, the LibTorch ones too (a long build)
set -euo pipefail
cd "$(dirname "$0")/.."
all=0
[[ ${1:-} == --all ]] && all=1
dir=build-sanitize
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DGRASPVS_SANITIZE=address,undefined >/dev/null
# LibTorch and OpenCV are not instrumented: their own allocations at exit are not ours to report
# (leak checking is off); everything else stops the test with a report.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_init_order=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
jobs=$(nproc)
if ((all)); then
  cmake --build "$dir" -j"$jobs"
  (cd "$dir" && ctest -j"$jobs" --output-on-failure)
else
  cmake --build "$dir" -j"$jobs" --target graspvs_core_tests graspvs
  "$dir/tests/graspvs_core_tests"
fi
