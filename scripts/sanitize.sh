#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer: builds build-sanitize/
# with -DGRASPVS_SANITIZE=address,undefined (-O1) and runs the tests there.
#
#   scripts/sanitize.sh            the LibTorch-free suite (graspvs_core_tests), as CI runs it; its
#                                  CLI tests run build/graspvs (Release, uninstrumented), so CI
#                                  does not build the LibTorch half a second time under ASan
#   scripts/sanitize.sh --all      every test, the LibTorch ones and the binary too (a long build)
set -euo pipefail
cd "$(dirname "$0")/.."
all=0
[[ ${1:-} == --all ]] && all=1
dir=build-sanitize
binary=
if ((!all)); then
  binary=$PWD/build/graspvs
  [[ -x $binary ]] || { echo "sanitize: $binary is missing: run scripts/setup.sh first" >&2; exit 1; }
fi
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DGRASPVS_SANITIZE=address,undefined -DGRASPVS_TEST_BINARY="$binary" >/dev/null
# LibTorch and OpenCV are not instrumented: their own allocations at exit are not ours to report
# (leak checking is off); everything else stops the test with a report.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_init_order=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
jobs=$(nproc)
if ((all)); then
  cmake --build "$dir" -j"$jobs"
  (cd "$dir" && ctest -j"$jobs" --output-on-failure)
else
  cmake --build "$dir" -j"$jobs" --target graspvs_core_tests
  # One gtest shard per core (GoogleTest's own sharding): 4.4 min against 6.9 in one process.
  pids=()
  for ((i = 0; i < jobs; ++i)); do
    GTEST_TOTAL_SHARDS=$jobs GTEST_SHARD_INDEX=$i "$dir/tests/graspvs_core_tests" >"$dir/shard_$i.log" 2>&1 &
    pids+=($!)
  done
  failed=0
  for ((i = 0; i < jobs; ++i)); do
    if wait "${pids[$i]}"; then
      echo "sanitize: shard $i of $jobs: $(grep -E '^\[  PASSED  \]' "$dir/shard_$i.log")"
    else
      failed=1
      echo "sanitize: shard $i of $jobs FAILED ($dir/shard_$i.log):"
      grep -E '^\[  FAILED  \]|runtime error|ERROR: AddressSanitizer' "$dir/shard_$i.log" | head -20
      tail -n 40 "$dir/shard_$i.log"
    fi
  done
  exit $failed
fi
