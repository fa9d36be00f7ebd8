#!/usr/bin/env bash
# Installs every build, test and tool dependency of perennial from Debian 12 packages.
# Safe to run twice: apt-get skips what is already installed. Run as root (or with sudo).
#   scripts/install-deps.sh          build, test and tool dependencies
#   scripts/install-deps.sh --fuzz   ... and the libFuzzer toolchain (fuzz/build.sh)
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libgeographiclib-dev libpcap-dev libyaml-cpp-dev libpng-dev zlib1g-dev
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libsqlite3-dev liblz4-dev libzstd-dev libbz2-dev bzip2
  libpq-dev postgresql-15
  librosbag-storage-dev librcpputils-dev librcutils-dev libament-index-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  tcpdump python3-matplotlib python3-yaml chromium
)
if [ "${1:-}" = "--fuzz" ]; then PACKAGES+=(clang-14 libclang-rt-14-dev llvm-14); fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
