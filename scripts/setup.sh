#!/usr/bin/env bash
# Installs the Debian 12 packages exoctl needs, if any is missing. Idempotent; quiet when all are present.
set -euo pipefail
packages=(cmake g++ make pkg-config libeigen3-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
          libgtest-dev libgmock-dev libedit-dev libbenchmark-dev rt-tests jq python3-matplotlib
          clang)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "setup: installing ${missing[*]}" >&2
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq >&2
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
