#!/usr/bin/env bash
# Formats every C++ file with the repo's .clang-format (clang-format 14).
#   scripts/format.sh          rewrite in place
#   scripts/format.sh --check  list files that need formatting, exit 1 if any
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
mapfile -t files < <(git ls-files '*.h' '*.cc')
if [[ "${1:-}" == "--check" ]]; then
  clang-format --dry-run -Werror "${files[@]}"
else
  clang-format -i "${files[@]}"
fi
