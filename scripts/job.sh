# Shared by the job scripts (main.sh, learned.sh, fdr.sh, explain.sh,
# monitor.sh, ...); source it, then call `job_start DEFAULT_OUT_DIR [PACKAGE
# ...]`: builds hindsight (setup.sh, which also installs the Debian PACKAGEs
# when missing), enters the output folder (OUT=dir overrides it) and defines
# `run ARGS...`, which prints and times one `hindsight ARGS...`.
# HINDSIGHT=path/to/hindsight uses that binary and builds nothing (the
# PACKAGEs must then be installed).
job_start() {
  local repo
  repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  if [[ -n "${HINDSIGHT:-}" ]]; then
    hs="$(cd "$(dirname "$HINDSIGHT")" && pwd)/$(basename "$HINDSIGHT")"
    local p
    for p in "${@:2}"; do
      dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
        { echo "job: needs the Debian package $p (apt-get install -y $p), or run without HINDSIGHT" >&2; exit 1; }
    done
  else
    # the CLI and its plugin, and the Python module (installed for /usr/bin/python3), no tests
    "$repo/scripts/setup.sh" default --target hindsight --target hindsight_python "${@:2}"
    hs="$repo/build/default/bin/hindsight"
  fi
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
