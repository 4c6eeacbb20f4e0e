#!/usr/bin/env bash
# The test command (README, CI): the whole suite on build/ (scripts/setup.sh built it), then the
# LibTorch-free suite under ASan + UBSan (scripts/sanitize.sh) and a short run of every fuzz
# target (scripts/fuzz.sh all 10).
set -euo pipefail
cd "$(dirname "$0")/.."
ctest --test-dir build --output-on-failure -j2
echo "== the LibTorch-free suite under AddressSanitizer and UndefinedBehaviorSanitizer =="
scripts/sanitize.sh
echo "== fuzz smoke: every parser of outside input, 10 s each =="
scripts/fuzz.sh all "${GRASPVS_FUZZ_SECONDS:-10}"
