#!/usr/bin/env bash
# Installs the Debian 12 packages fieldtrack needs (only those missing), then configures and builds.
#   tools/setup.sh BUILD_DIR [extra cmake arguments...]
# Needs root only when something is missing. Builds with -j2 (the vehicle computer has 2 cores).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:?usage: tools/setup.sh BUILD_DIR [cmake args...]}
shift

packages=(
  g++ cmake make pkg-config ccache
  libeigen3-dev libboost-dev libserial-dev libspdlog-dev nlohmann-json3-dev libsystemd-dev
  libgeographiclib-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format clang-tidy
  systemd tmux
  dpkg-dev file python3 groff-base   # tools/check-package.sh: cpack DEB (dpkg-shlibdeps, file), its helpers, man pages
)
# The fuzz build (tools/fuzz.sh) compiles with clang and links libFuzzer and the sanitizer runtimes.
if [[ " $* " == *" -DFIELDTRACK_FUZZ=ON "* ]]; then
  packages+=(clang-14 libclang-rt-14-dev libfuzzer-14-dev)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  if [ "$(id -u)" -ne 0 ]; then
    echo "fieldtrack setup: missing packages: ${missing[*]}; run this as root to install them" >&2
    exit 1
  fi
  echo "fieldtrack setup: installing ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@"
cmake --build "$build" -j2
