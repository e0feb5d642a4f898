#!/usr/bin/env bash
# The whole test suite: builds hindsight and runs every test with CTest.
#   scripts/test.sh             optimised build, every test (unit + CLI)
#   scripts/test.sh --sanitize  AddressSanitizer + UBSan build, every test again
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset=default
if [[ "${1:-}" == "--sanitize" ]]; then preset=asan; fi
"$repo/scripts/setup.sh" "$preset"
cd "$repo"
if [[ "$preset" == asan ]]; then
  ctest --preset asan
else
  ctest --preset default
fi
