# Shared by the job scripts (main.sh, learned.sh); source it, then call
# `job_start DEFAULT_OUT_DIR`: builds hindsight (setup.sh), enters the output
# folder (OUT=dir overrides it) and defines `run ARGS...`, which prints and
# times one `hindsight ARGS...`.
job_start() {
  local repo
  repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  "$repo/scripts/setup.sh" default --target hindsight  # the CLI and its plugin, no tests
  hs="$repo/build/default/bin/hindsight"
  out="${OUT:-$repo/$1}"
  mkdir -p "$out"
  cd "$out"
}
run() {
  echo "== hindsight $*"
  local start=$SECONDS
  "$hs" "$@"
  echo "   ($((SECONDS - start)) s)"
}
