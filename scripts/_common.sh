# Shared set-up for scripts/book and scripts/test (sourced, not run).
# Creates the isolated environment .venv when missing (or when environment.txt or pyproject.toml
# changed), installs the pinned environment.txt and walkerlab (editable), and exports the
# build folders. Everything generated lives under build/ and book/_build/ (git-ignored).
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${WALKERLAB_VENV:-$REPO/.venv}"
PY="$VENV/bin/python"
BUILD="$REPO/build"

export WALKERLAB_RESULTS="${WALKERLAB_RESULTS:-$BUILD/results}"
# the library's generated equations and kernels
export WALKERLAB_BUILD_DIR="${WALKERLAB_BUILD_DIR:-$BUILD}"
# numba's on-disk cache: the second run of anything starts without recompiling
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$BUILD/numba-cache}"
export PYTHONHASHSEED=0
# no first-run notice on stderr (walkerlab.compile_notice): the book check rejects stderr
# output in executed notebooks
export WALKERLAB_COMPILE_NOTICE="${WALKERLAB_COMPILE_NOTICE:-0}"
export PIP_DISABLE_PIP_VERSION_CHECK=1

log() { printf '\n[walkerlab %s] %s\n' "$(date +%H:%M:%S)" "$*"; }

# pip, minus the notes this machine's pip configuration prints for every package
quiet_pip() {
    "$PY" -m pip -q "$@" 2> >(grep -v "^WARNING: Location 'file:" >&2)
}

ensure_env() {
    local stamp="$VENV/.walkerlab-env" want
    want="$(cat "$REPO/environment.txt" "$REPO/pyproject.toml" | sha256sum | cut -c1-16)"
    if [[ ! -x "$PY" ]]; then
        log "creating the isolated environment $VENV"
        python3 -m venv "$VENV"
    fi
    if [[ "$(cat "$stamp" 2>/dev/null || true)" != "$want" ]]; then
        log "installing environment.txt and walkerlab into $VENV"
        quiet_pip install pip==26.3
        quiet_pip install -r "$REPO/environment.txt"
        quiet_pip install --no-deps --no-build-isolation -e "$REPO"
        # the book's machinery (src/walkerbook) is not part of the walkerlab wheel: put the
        # checkout's src/ on the environment's path for it
        "$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])' \
            | xargs -I{} sh -c "echo '$REPO/src' > {}/walkerbook-checkout.pth"
        "$PY" -m pip check
        echo "$want" > "$stamp"
    fi
    mkdir -p "$BUILD" "$WALKERLAB_RESULTS" "$NUMBA_CACHE_DIR"
    export PATH="$VENV/bin:$PATH"
}

ensure_chromium() {
    if command -v chromium >/dev/null 2>&1; then return; fi
    log "installing Debian's chromium (needed by the book check)"
    local sudo=""
    [[ "$(id -u)" == 0 ]] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium >/dev/null
    command -v chromium >/dev/null 2>&1 || { echo "chromium could not be installed" >&2; exit 1; }
}
