#!/usr/bin/env bash
# The whole test suite: builds hindsight and runs every test with CTest.
#   scripts/test.sh             optimised build, every test (unit + CLI)
#   scripts/test.sh --sanitize  AddressSanitizer + UBSan build, every unit test again
#                               (not the CLI end-to-end tests: the CLI binary links
#                               LibTorch, whose start-up under ASan costs ~2 s per
#                               run, ~150 runs; they run in the optimised pass, and
#                               the asan preset does not build the CLI at all)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset=default
if [[ "${1:-}" == "--sanitize" ]]; then preset=asan; fi
# chromium: the report's browser test (headless: DOM, screenshot, console).
"$repo/scripts/setup.sh" "$preset" chromium
cd "$repo"
if [[ "$preset" == asan ]]; then
  ctest --preset asan --label-exclude cli
else
  ctest --preset default
fi
