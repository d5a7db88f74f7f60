# doblab in containers (docs/design.md §10): a build stage that compiles and `cmake --install`s doblab,
# and a slim runtime stage with the runtime libraries only. Plain Dockerfile syntax (no BuildKit
# extensions), so the legacy builder of Debian's docker.io builds it. Build context: the repository
# root, e.g. `docker build -f docker/Dockerfile -t doblab .` (see docker/README.md).
ARG BASE_IMAGE=debian:bookworm

FROM ${BASE_IMAGE} AS build
ENV DEBIAN_FRONTEND=noninteractive
# GTest and benchmark only because the top-level CMakeLists finds them; no test is built here.
# npm: the dashboard's `npm ci` (web/package-lock.json) runs at build time.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      cmake g++ make pkg-config fastddsgen \
      libfastrtps-dev libfastcdr-dev libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev \
      libgtest-dev libbenchmark-dev libcpp-httplib-dev libssl-dev npm libwebsocketpp-dev libasio-dev \
      zlib1g-dev libzstd-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
# What the build reads, nothing else: a change elsewhere (docs, docker/, scripts) keeps the
# compiled layer cached.
COPY CMakeLists.txt CMakePresets.json ./
COPY idl idl
COPY cmake cmake
COPY core core
COPY transport transport
COPY session session
COPY launch launch
COPY nodes nodes
COPY cli cli
COPY bench bench
COPY tests tests
COPY config config
COPY docs docs
COPY LICENSE ./
COPY dashboard dashboard
COPY web web
COPY scripts/*.py scripts/make-pki.sh scripts/
# Two jobs: the image builds on machines where other work shares the cores.
# UPLOT_DIR: uPlot's dist files staged in the context by the builder (scripts/docker-test.sh
# stages the host build's, from the same lock file); empty = `npm ci` inside the build.
ARG UPLOT_DIR=
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DDOBLAB_UPLOT_DIR=${UPLOT_DIR} \
 && cmake --build /build -j2 --target doblab doblab-plant doblab-controller doblab-monitor doblab-pingpong \
 && cmake --install /build --prefix /opt/doblab

FROM ${BASE_IMAGE}
ENV DEBIAN_FRONTEND=noninteractive
COPY docker/install-runtime.sh /tmp/install-runtime.sh
RUN sh /tmp/install-runtime.sh && rm /tmp/install-runtime.sh
COPY --from=build /opt/doblab /opt/doblab
COPY docker/doblab-node.sh /opt/doblab/bin/doblab-node
ENV PATH=/opt/doblab/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
WORKDIR /results
ENTRYPOINT ["/opt/doblab/bin/doblab-node"]
