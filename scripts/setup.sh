#!/usr/bin/env bash
# Set up the project-local virtual environment .venv/ (idempotent).
#
#   scripts/setup.sh            create/update .venv, install pinned deps, the package, baxter_core_msgs
#
# Steps are skipped when already done (stamp files hold a hash of their inputs).
# Needs: Python >= 3.11 with venv, a C/C++ compiler (for the interface build).
# As root on Debian/Ubuntu, missing system packages are installed with apt-get.
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$REPO/.venv"
PYTHON="${PYTHON:-python3}"
log() { printf 'setup: %s\n' "$*" >&2; }

apt_install() {
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    log "installing system packages: $*"
    DEBIAN_FRONTEND=noninteractive apt-get update -qq >/dev/null
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null
  else
    log "please install: $* (e.g. sudo apt-get install $*)"
    exit 1
  fi
}

command -v "$PYTHON" >/dev/null || apt_install python3 python3-venv
"$PYTHON" - <<'PY' || { log "Python >= 3.11 is required (found $("$PYTHON" --version 2>&1)); set PYTHON=python3.11"; exit 1; }
import sys
sys.exit(0 if sys.version_info >= (3, 11) else 1)
PY
command -v c++ >/dev/null && command -v cc >/dev/null || apt_install build-essential
# A PostgreSQL server: test/test_tune.py starts one (in a temporary directory) for the scale-out test.
if ! compgen -G "/usr/lib/postgresql/*/bin/initdb" >/dev/null && ! command -v initdb >/dev/null; then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    apt_install postgresql
  else
    log "no PostgreSQL server found: the tuning-on-PostgreSQL test will fail (sudo apt-get install postgresql)"
  fi
fi

if [[ ! -x "$VENV/bin/python" ]]; then
  log "creating $VENV"
  "$PYTHON" -m venv "$VENV" 2>/dev/null || { apt_install python3-venv; rm -rf "$VENV"; "$PYTHON" -m venv "$VENV"; }
fi
PIP=("$VENV/bin/python" -m pip --disable-pip-version-check -q)

hash_of() { cat "$@" | sha256sum | cut -d' ' -f1; }

REQ_HASH=$(hash_of "$REPO/requirements.txt")
if [[ "$(cat "$VENV/.requirements.stamp" 2>/dev/null)" != "$REQ_HASH" ]]; then
  log "installing pinned dependencies (requirements.txt)"
  "${PIP[@]}" install -r "$REPO/requirements.txt"
  echo "$REQ_HASH" >"$VENV/.requirements.stamp"
fi

PKG_HASH=$(hash_of "$REPO/setup.py" "$REPO/setup.cfg")
if [[ "$(cat "$VENV/.package.stamp" 2>/dev/null)" != "$PKG_HASH" ]] || [[ ! -x "$VENV/bin/baxter-dac" ]]; then
  log "installing baxter_dac (editable)"
  "${PIP[@]}" install --no-deps --no-build-isolation -e "$REPO"
  echo "$PKG_HASH" >"$VENV/.package.stamp"
fi
# setup.cfg sends console scripts to lib/baxter_dac (where `ros2 run` looks); link the CLI into bin/.
if [[ -x "$VENV/lib/baxter_dac/baxter-dac" ]]; then
  ln -sf ../lib/baxter_dac/baxter-dac "$VENV/bin/baxter-dac"
fi
[[ -x "$VENV/bin/baxter-dac" ]] || { log "ERROR: $VENV/bin/baxter-dac was not installed"; exit 1; }

bash "$REPO/scripts/build_msgs.sh" "$VENV"
log "ready: $VENV/bin/baxter-dac"
