#!/usr/bin/env bash
# Installs (apt) only the packages doblab needs that are missing. Idempotent.
set -euo pipefail
pkgs=(cmake g++ make pkg-config
      libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
      libeigen3-dev libyaml-cpp-dev libgtest-dev googletest libbenchmark-dev
      python3 python3-matplotlib nlohmann-json3-dev iproute2
      libcpp-httplib-dev chromium nodejs
      libwebsocketpp-dev libasio-dev   # the Foxglove WebSocket server (dashboard/foxglove_server.cpp)
      zlib1g-dev libzstd-dev           # the MCAP writer's CRC32 and zstd chunks (core/rundir/mcap_writer.cpp)
      openssl libssl-dev   # DDS Security: scripts/make-pki.sh, transport/security.cpp
      cyclonedds-dev cyclonedds-tools)  # the other-vendor outsider of tests/cyclone (idlc, libddsc)
# npm: Debian's nodejs needs the npm package; a nodejs that ships npm itself conflicts with it.
command -v npm >/dev/null 2>&1 || pkgs+=(npm)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#pkgs[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
