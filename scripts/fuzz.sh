#!/usr/bin/env bash
# The parsers of outside input under libFuzzer, AddressSanitizer and UBSan (clang-14).
# Builds build-fuzz/ (-DGRASPVS_FUZZ=ON: the torch-free library and tests/fuzz/) and runs each
# target for SECONDS (default 60) from its seed corpus (tests/fuzz/corpus/TARGET, checked in);
# new inputs go to build-fuzz/corpus/TARGET. Prints the executions of each and stops at the
# first finding (the crashing input is left in build-fuzz/). With RUNS, each target runs that many
# executions instead of SECONDS (how docs/reliability.md's 10^6 counts were reached).
#
#   scripts/fuzz.sh [TARGET|all] [SECONDS] [RUNS]      TARGET: rectangles labels scene_yaml config splits image checkpoint_meta png
set -euo pipefail
cd "$(dirname "$0")/.."
which=${1:-all}
seconds=${2:-60}
runs=${3:-}
limit=(-max_total_time="$seconds")
[[ -n $runs ]] && limit=(-runs="$runs")
targets=(rectangles labels scene_yaml config splits image checkpoint_meta png)
[[ $which != all ]] && targets=("$which")
dir=build-fuzz
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 -DGRASPVS_FUZZ=ON >/dev/null
cmake --build "$dir" -j"$(nproc)" >/dev/null
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for t in "${targets[@]}"; do
  mkdir -p "$dir/corpus/$t"
  log="$dir/fuzz_$t.log"
  if ! (cd "$dir" && "./tests/fuzz/fuzz_$t" "${limit[@]}" -print_final_stats=1 -rss_limit_mb=4096 \
        "corpus/$t" "../tests/fuzz/corpus/$t") >"$log" 2>&1; then
    echo "fuzz_$t: FINDING (see $log)"; tail -30 "$log"; exit 1
  fi
  executed=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
  seconds_run=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | grep -o '[0-9]* second' | grep -o '[0-9]*' || echo '?')
  echo "fuzz_$t: $executed executions in ${seconds_run} s, no finding"
done
