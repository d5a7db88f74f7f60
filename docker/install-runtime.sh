#!/bin/sh
# The runtime libraries of doblab's executables on Debian bookworm, for both images
# (docker/Dockerfile's runtime stage and docker/Dockerfile.prebuilt): nothing to build with.
set -eu
apt-get update
apt-get install -y --no-install-recommends libfastrtps2.9 libfastcdr1 libyaml-cpp0.7 libssl3 openssl zlib1g libzstd1 \
  fastdds-tools  # fast-discovery-server: `doblab discovery-server`
apt-get clean
rm -rf /var/lib/apt/lists/*
