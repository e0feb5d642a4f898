#!/usr/bin/env bash
# The whole test suite: builds hindsight and runs every test with CTest.
#   scripts/test.sh             optimised build, every test (unit + CLI)
#   scripts/test.sh --sanitize  AddressSanitizer + UBSan build, every test again: unit,
#                               the LibTorch plugin's, and the CLI end-to-end tests (the
#                               CLI and the plugin are built with the sanitizers too)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# The real pedestrian recordings are not in the repository: the tests that
# need them read $HINDSIGHT_DATA_DIR (the folder that holds citr/ and eth_ucy/,
# docs/socialnav.md "The real-data folder") and are skipped without it.
data_doc='docs/socialnav.md, "The real-data folder"'
if [[ -z "${HINDSIGHT_DATA_DIR:-}" ]]; then
  echo "test.sh: real-data tests will be skipped: HINDSIGHT_DATA_DIR is not set ($data_doc)"
elif [[ -d "$HINDSIGHT_DATA_DIR/citr" && -d "$HINDSIGHT_DATA_DIR/eth_ucy" ]]; then
  HINDSIGHT_DATA_DIR="$(cd "$HINDSIGHT_DATA_DIR" && pwd)"  # absolute: the tests run elsewhere
  export HINDSIGHT_DATA_DIR
  echo "test.sh: real-data tests will run on HINDSIGHT_DATA_DIR=$HINDSIGHT_DATA_DIR"
else
  echo "test.sh: real-data tests will be skipped: HINDSIGHT_DATA_DIR=$HINDSIGHT_DATA_DIR" \
    "has no citr/ and eth_ucy/ folders ($data_doc)"
fi
preset=default
if [[ "${1:-}" == "--sanitize" ]]; then preset=asan; fi
# chromium: the report's browser test (headless: DOM, screenshot, console).
"$repo/scripts/setup.sh" "$preset" chromium
cd "$repo"
ctest --preset "$preset"
