#!/usr/bin/env bash
# Installs the Debian packages listed in debian-packages.txt.
# Idempotent: prints nothing and touches nothing when every package is already installed.
set -euo pipefail

list="${1:-$(dirname "$0")/../debian-packages.txt}"
if [[ ! -r "$list" ]]; then
  echo "install-deps: cannot read package list '$list'" >&2
  exit 2
fi

mapfile -t wanted < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' "$list" | grep -v '^$')

missing=()
for pkg in "${wanted[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)"
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null; then
    SUDO=sudo
  else
    echo "install-deps: missing packages (${missing[*]}) and not root; run 'make deps' as root" >&2
    exit 1
  fi
else
  SUDO=
fi

echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
