#!/usr/bin/env bash
# Installs what the tree needs; quick when everything is already there.
#   tools/deps.sh apt    Debian packages (root; prints the command otherwise)
#   tools/deps.sh venv   the project's .venv with pc_bridge editable + test tools
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(
  make cmake g++ pkg-config git
  gcc-avr avr-libc binutils-avr avrdude
  simavr libsimavr-dev libelf-dev
  libeigen3-dev libgtest-dev libtinyxml2-dev
  mpich libmpich-dev
  clang-14 libclang-rt-14-dev
  python3 python3-venv
)

missing_apt() {
  local pkg status
  for pkg in "${APT_PACKAGES[@]}"; do
    status=$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null || true)
    [ "$status" = "installed" ] || printf '%s\n' "$pkg"
  done
}

deps_apt() {
  local missing
  missing=$(missing_apt | tr '\n' ' ')
  [ -z "${missing// }" ] && return 0
  local cmd="apt-get install -y --no-install-recommends $missing"
  if [ "$(id -u)" -ne 0 ]; then
    echo "error: missing Debian packages: $missing" >&2
    echo "Run as root:  apt-get update && $cmd" >&2
    exit 1
  fi
  echo "deps: installing $missing"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  # shellcheck disable=SC2086
  apt-get install -y -qq --no-install-recommends $missing >/dev/null
}

deps_venv() {
  local stamp=.venv/.deps-stamp
  local want
  want=$(cat pyproject.toml | sha256sum | cut -c1-16)
  if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && [ -x .venv/bin/python ]; then
    return 0
  fi
  echo "deps: setting up .venv"
  [ -x .venv/bin/python ] || python3 -m venv .venv
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -e '.[dev]'
  echo "$want" > "$stamp"
}

case "${1:-all}" in
  apt) deps_apt ;;
  venv) deps_venv ;;
  all) deps_apt; deps_venv ;;
  *) echo "usage: $0 [apt|venv|all]" >&2; exit 2 ;;
esac
