#!/usr/bin/env bash
# The whole test suite: builds hindsight and runs every test with CTest.
#   scripts/test.sh             optimised build, every test (unit + CLI)
#   scripts/test.sh --sanitize  AddressSanitizer + UBSan build, every test again: unit,
#                               the LibTorch plugin's, and the CLI end-to-end tests (the
#                               CLI and the plugin are built with the sanitizers too)
#   scripts/test.sh --fuzz      clang + libFuzzer build of fuzz/: every reader of outside
#                               data fuzzed for HINDSIGHT_FUZZ_SECONDS (15) from its seeds,
#                               failing on any finding (docs/reliability.md, "Fuzzing")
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
case "${1:-}" in
  "") ;;
  --sanitize) preset=asan ;;
  --fuzz) preset=fuzz ;;
  *) echo "test.sh: unknown option '$1' (expected --sanitize or --fuzz)" >&2; exit 2 ;;
esac
if [[ "$preset" == fuzz ]]; then
  # clang and its libFuzzer runtime; only the fuzz targets and the libraries
  # they read with are built (the preset's build target hindsight_fuzzers).
  "$repo/scripts/setup.sh" fuzz clang libclang-rt-14-dev
else
  # chromium: the report's browser test (headless: DOM, screenshot, console).
  "$repo/scripts/setup.sh" "$preset" chromium
fi
cd "$repo"
# The set-up installed the Python module for Debian's /usr/bin/python3
# (docs/python.md): it must import from anywhere, without PYTHONPATH.
if [[ "$preset" == default && -f build/default/python/hindsight/__init__.py && $(id -u) -eq 0 ]]; then
  where=$(cd / && env -u PYTHONPATH /usr/bin/python3 -c "import hindsight; print(hindsight.__file__)") ||
    { echo "test.sh: /usr/bin/python3 cannot import hindsight after the set-up" >&2; exit 1; }
  echo "test.sh: /usr/bin/python3 imports hindsight from $where"
fi
ctest --preset "$preset"
