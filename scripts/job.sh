# Shared by the job scripts (main.sh, learned.sh); source it, then call
# `job_start DEFAULT_OUT_DIR`: builds hindsight (setup.sh), enters the output
# folder (OUT=dir overrides it) and defines `run ARGS...`, which prints and
# times one `hindsight ARGS...`.
job_start() {
  local repo
  repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  # the CLI and its plugin, and the Python module (installed for /usr/bin/python3), no tests
  "$repo/scripts/setup.sh" default --target hindsight --target hindsight_python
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
