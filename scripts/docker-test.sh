#!/usr/bin/env bash
# The docker test (docs/design.md §10): builds the doblab image, runs plant, controller and
# monitor in three containers (docker/compose.yaml) on a shortened paper Fig. 6 regulation case and
# requires the monitor's trajectory.csv to equal `doblab simulate` byte for byte.
#
# Runs with Debian packages only and no registry: docker.io, docker-compose and debootstrap from
# apt; the base image is made with debootstrap from the apt mirror and `docker import`ed (kept
# between runs). A Docker engine already running (DOCKER_HOST, else /var/run/docker.sock) is used
# as it is: nothing of its configuration is touched, only this test's compose project (its own
# network, 198.51.100.0/28) is made and removed. Otherwise this script starts dockerd itself (no
# systemd) with a daemon configuration of its own (a file in its work directory, never
# /etc/docker/daemon.json) and always tears down what it set up: the compose project, dockerd (by
# pid), docker's iptables chains and rules, docker0 and the compose bridge, ip_forward; then it runs
# itself once more beside that engine (the "already running" case) before stopping it. Every docker
# network is in 198.51.100.0/24. Prints "SKIP: reason" and exits 0 only when no engine can run here.
#
# usage: scripts/docker-test.sh [--from-source] [--bench]   (env: BUILD=build dir, default ./build;
#        DOBLAB_DOMAIN=N the DDS domain of the containers' nodes, default 160)
#   (default)      the image is docker/Dockerfile.prebuilt around `cmake --install $BUILD`: the
#                  binaries the host's tests ran (a bookworm host only; otherwise as --from-source)
#   --from-source  the image is docker/Dockerfile, which compiles doblab inside its build stage
#                  (what `docker-compose build` does; `make test-full`)
#   --bench        then, on the same engine, docker/bench-compose.sh: lockstep rate across
#                  containers against bare doblab-pingpong across the same two containers
set -euo pipefail
BENCH=0
FROM_SOURCE=0
for arg in "$@"; do
  case "$arg" in
    --bench) BENCH=1 ;;
    --from-source) FROM_SOURCE=1 ;;
    *) echo "usage: scripts/docker-test.sh [--from-source] [--bench]" >&2; exit 2 ;;
  esac
done

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=${BUILD:-$ROOT/build}
case "$BUILD" in /*) ;; *) BUILD=$ROOT/$BUILD ;; esac
IMAGE=doblab:docker-test
BASE=local/debian:bookworm
PROJECT=doblabtest
DURATION=0.2                 # 2000 lockstep samples at T_s = 1e-4 s
DOMAIN=${DOBLAB_DOMAIN:-160}  # the bridge network is private; any domain works
case "$DOMAIN" in ''|*[!0-9]*) echo "DOBLAB_DOMAIN: expected an integer in [0, 232], got '$DOMAIN'" >&2; exit 2 ;; esac
[ "$DOMAIN" -le 232 ] || { echo "DOBLAB_DOMAIN: expected an integer in [0, 232], got '$DOMAIN'" >&2; exit 2; }
SOCK=/run/doblab-docker-test.sock
PIDFILE=/run/doblab-docker-test.pid
T0=$(date +%s)

say() { echo "docker-test [$(( $(date +%s) - T0 )) s]: $*"; }
skip() { echo "SKIP: docker test: $*"; exit 0; }
fail() { echo "FAIL: docker test: $*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || skip "needs root to run a Docker engine (uid $(id -u))"
[ -x "$BUILD/doblab" ] || fail "$BUILD/doblab not found: build first (make build)"
[ -e /sys/fs/cgroup ] || skip "no /sys/fs/cgroup: a container engine cannot run here"

# One docker test at a time on this machine (they would share docker0 and the iptables chains);
# the run beside our own engine (NESTED) is inside the lock of the run that started that engine.
NESTED=${DOBLAB_DOCKER_TEST_NESTED:-0}
if [ "$NESTED" != 1 ]; then
  exec 9>/run/lock/doblab-docker-test.lock
  flock -w 900 9 || fail "another docker test held /run/lock/doblab-docker-test.lock for 15 min"
fi

# ---------------------------------------------------------------- the apt mirror
mirror=""
for f in /etc/apt/sources.list.d/*.sources; do
  [ -e "$f" ] || continue
  mirror=$(awk '/^URIs:/ {for (i = 2; i <= NF; i++) if ($i !~ /security/) {print $i; exit}}' "$f")
  [ -n "$mirror" ] && break
done
if [ -z "$mirror" ]; then
  mirror=$(cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null |
           awk '$1 == "deb" {for (i = 2; i <= NF; i++) if ($i ~ /^https?:\/\// && $i !~ /security/) {print $i; exit}}')
fi
[ -n "$mirror" ] || fail "no Debian mirror found in /etc/apt/sources.list{,.d}"
mirror_host=${mirror#*://}
mirror_host=${mirror_host%%/*}
mirror_host=${mirror_host%%:*}
mirror_ips=$(getent ahostsv4 "$mirror_host" | awk '{print $1}' | sort -u)
[ -n "$mirror_ips" ] || fail "cannot resolve the apt mirror host $mirror_host"
for ip in $mirror_ips; do
  case "$ip" in
    198.51.100.*) fail "the apt mirror $mirror_host resolves to $ip, inside 198.51.100.0/24 where docker's networks go" ;;
    127.*) fail "the apt mirror $mirror_host is $ip (loopback): containers cannot reach it" ;;
  esac
done
mirror_ip=$(echo "$mirror_ips" | head -1)
say "apt mirror $mirror ($mirror_host = $mirror_ip)"
# The image's build runs `npm ci` for the dashboard: the npm registry needs an --add-host too.
npm_host=registry.npmjs.org
npm_ip=$(getent ahostsv4 "$npm_host" | awk '{print $1; exit}')
[ -n "$npm_ip" ] || fail "cannot resolve the npm registry host $npm_host"
case "$npm_ip" in 198.51.100.*) fail "$npm_host resolves to $npm_ip, inside 198.51.100.0/24" ;; esac

# ---------------------------------------------------------------- packages
missing=()
for p in docker.io docker-compose debootstrap iptables; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  say "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  timeout 300 apt-get update -qq || skip "apt-get update failed: cannot install a Docker engine"
  timeout 600 apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null ||
    skip "apt-get install ${missing[*]} failed: cannot install a Docker engine"
fi
DOCKER=/usr/bin/docker  # the client of Debian's engine (legacy builder, no buildx needed)
command -v dockerd >/dev/null || skip "dockerd missing after installing docker.io"
[ -x "$DOCKER" ] || DOCKER=$(command -v docker)
export DOCKER_BUILDKIT=0 COMPOSE_DOCKER_CLI_BUILD=0

# Does the IPv4 subnet A.B.C.D/N share an address with 198.51.100.0/28 (the compose network)?
overlaps_compose_subnet() {
  local addr=${1%/*} bits=${1#*/} a b c d
  case "$1" in *:*|*[!0-9./]*) return 1 ;; esac  # IPv6 or not an address: no overlap
  IFS=. read -r a b c d <<<"$addr"
  local lo=$(( (a << 24) | (b << 16) | (c << 8) | d )) ours=$(( (198 << 24) | (51 << 16) | (100 << 8) ))
  local size=$(( 1 << (32 - bits) ))
  lo=$(( lo / size * size ))
  [ $(( lo )) -le $(( ours + 15 )) ] && [ $(( lo + size - 1 )) -ge "$ours" ]
}

# ---------------------------------------------------------------- engine, with teardown
# An engine already running is used as it is (EXISTING); else ours is started below.
EXISTING=""
for host in ${DOCKER_HOST:-} unix:///var/run/docker.sock; do
  if DOCKER_HOST=$host timeout 20 "$DOCKER" info >/dev/null 2>&1; then EXISTING=$host; break; fi
done
if [ -n "$EXISTING" ]; then
  export DOCKER_HOST=$EXISTING
  # Its networks must leave our compose subnet (198.51.100.0/28) free.
  for net in $("$DOCKER" network ls -q); do
    name=$("$DOCKER" network inspect -f '{{.Name}}' "$net")
    [ "$name" = "${PROJECT}_loop" ] && continue  # ours, from an interrupted run: compose reuses it
    for subnet in $("$DOCKER" network inspect -f '{{range .IPAM.Config}}{{.Subnet}} {{end}}' "$net"); do
      overlaps_compose_subnet "$subnet" &&
        fail "the running engine's network $name ($subnet) overlaps 198.51.100.0/28, the test's compose network"
    done
  done
else
  export DOCKER_HOST=unix://$SOCK
  ip link show docker0 >/dev/null 2>&1 &&
    fail "docker0 exists but no engine answers on DOCKER_HOST or /var/run/docker.sock: a stopped engine left it; remove it first"
fi
for ip in $(ip -4 -o addr show | awk '{print $4}'); do
  case "$ip" in 198.51.100.*)
    [ -n "$EXISTING" ] || fail "this host already uses $ip: docker's networks would collide" ;;
  esac
done
forward_before=$(cat /proc/sys/net/ipv4/ip_forward)
bridges_before=$(ip -o link show type bridge 2>/dev/null | awk -F': ' '{print $2}' | sort)
forward_policy_before=$(iptables -S FORWARD 2>/dev/null | awk '$1 == "-P" {print $3}')
WORK=$(mktemp -d /tmp/doblab-docker-test.XXXXXX)
dockerd_pid=""

remove_iptables() {
  local t chain rule
  for t in filter nat; do
    # Rules of the built-in chains that jump into docker's chains or name its bridges...
    iptables -t "$t" -S 2>/dev/null | grep -E '^-A (INPUT|FORWARD|OUTPUT|PREROUTING|POSTROUTING) ' |
      grep -E 'DOCKER|docker0|br-[0-9a-f]{12}|198\.51\.100\.' | while read -r rule; do
        # shellcheck disable=SC2086
        iptables -t "$t" -D ${rule#-A } 2>/dev/null || true
      done
    # ...then docker's own chains.
    for chain in $(iptables -t "$t" -S 2>/dev/null | awk '$1 == "-N" && $2 ~ /^DOCKER/ {print $2}'); do
      iptables -t "$t" -F "$chain" 2>/dev/null || true
    done
    for chain in $(iptables -t "$t" -S 2>/dev/null | awk '$1 == "-N" && $2 ~ /^DOCKER/ {print $2}'); do
      iptables -t "$t" -X "$chain" 2>/dev/null || true
    done
  done
  [ -n "$forward_policy_before" ] && iptables -P FORWARD "$forward_policy_before" 2>/dev/null || true
}

compose_down() {
  (cd "$ROOT/docker" && DOBLAB_IMAGE=$IMAGE DOBLAB_RESULTS=$WORK/results timeout 60 \
    docker-compose -p "$PROJECT" -f compose.yaml -f compose.discovery.yaml down --remove-orphans -t 5 >/dev/null 2>&1)
}

teardown() {
  local rc=$?
  set +e
  if [ -n "$EXISTING" ]; then  # someone else's engine: only our compose project goes
    compose_down
    rm -rf "$WORK"
    say "torn down (the compose project; the running engine at $EXISTING left as it was)"
    exit "$rc"
  fi
  if [ -n "$dockerd_pid" ] && kill -0 "$dockerd_pid" 2>/dev/null; then
    compose_down
    kill -TERM "$dockerd_pid" 2>/dev/null
    for _ in $(seq 1 100); do kill -0 "$dockerd_pid" 2>/dev/null || break; sleep 0.2; done
    kill -0 "$dockerd_pid" 2>/dev/null && kill -KILL "$dockerd_pid" 2>/dev/null
  fi
  remove_iptables
  ip link del docker0 2>/dev/null
  for br in $(ip -o link show type bridge 2>/dev/null | awk -F': ' '{print $2}' | grep -E '^br-[0-9a-f]{12}$'); do
    echo "$bridges_before" | grep -qx "$br" || ip link del "$br" 2>/dev/null  # only the ones made now
  done
  echo "$forward_before" > /proc/sys/net/ipv4/ip_forward
  rm -f "$SOCK" "$PIDFILE"
  if [ "$rc" -ne 0 ] && [ -d "$WORK" ]; then  # keep the evidence of a failure
    rm -rf /tmp/doblab-docker-test-failed && mkdir -p /tmp/doblab-docker-test-failed
    cp -r "$WORK"/results "$WORK"/sim "$WORK"/*.log /tmp/doblab-docker-test-failed/ 2>/dev/null
    say "kept the results and logs of this failure in /tmp/doblab-docker-test-failed"
  fi
  rm -rf "$WORK"
  say "torn down (dockerd stopped, iptables chains, docker0 and the compose bridge removed, ip_forward=$forward_before)"
  exit "$rc"
}
trap teardown EXIT
trap 'exit 130' INT TERM

if [ -z "$EXISTING" ]; then
# Our own engine's configuration, in our work directory: the host's /etc/docker is not touched.
cat > "$WORK/daemon.json" <<EOF
{
  "bip": "198.51.100.241/28",
  "default-address-pools": [{"base": "198.51.100.128/26", "size": 28}],
  "storage-driver": "overlay2",
  "ipv6": false,
  "features": {"buildkit": false}
}
EOF
say "starting dockerd ($WORK/daemon.json: bip 198.51.100.241/28, pools 198.51.100.128/26)"
dockerd --config-file "$WORK/daemon.json" -H "$DOCKER_HOST" --pidfile "$PIDFILE" >"$WORK/dockerd.log" 2>&1 &
dockerd_pid=$!
for _ in $(seq 1 150); do
  "$DOCKER" info >/dev/null 2>&1 && break
  kill -0 "$dockerd_pid" 2>/dev/null || break
  sleep 0.2
done
if ! "$DOCKER" info >/dev/null 2>&1; then
  tail -5 "$WORK/dockerd.log" >&2
  skip "dockerd did not come up within 30 s (log above): no container engine can run here"
fi
say "dockerd $("$DOCKER" version -f '{{.Server.Version}}') up (pid $dockerd_pid)"
else
  say "using the Docker engine already running at $EXISTING ($("$DOCKER" version -f '{{.Server.Version}}')): its configuration is left alone"
fi

# ---------------------------------------------------------------- base image, cached
if ! "$DOCKER" image inspect "$BASE" >/dev/null 2>&1; then
  say "making $BASE with debootstrap --variant=minbase bookworm from $mirror"
  timeout 900 debootstrap --variant=minbase bookworm "$WORK/rootfs" "$mirror" >"$WORK/debootstrap.log" 2>&1 ||
    { tail -20 "$WORK/debootstrap.log" >&2; fail "debootstrap failed"; }
  rm -rf "$WORK"/rootfs/var/cache/apt/archives/*.deb "$WORK"/rootfs/var/lib/apt/lists/*
  tar -C "$WORK/rootfs" -c . | timeout 300 "$DOCKER" import - "$BASE" >/dev/null
  rm -rf "$WORK/rootfs"
else
  say "$BASE present (cached)"
fi

# ---------------------------------------------------------------- image
if [ "$FROM_SOURCE" -eq 0 ]; then
  codename=$(. /etc/os-release 2>/dev/null && echo "${VERSION_CODENAME:-}")
  if [ "$codename" != bookworm ]; then
    say "this host is not Debian bookworm (${codename:-unknown}): its binaries may not run in the image; building from source"
    FROM_SOURCE=1
  fi
fi
if [ "$FROM_SOURCE" -eq 0 ]; then
  # The host build's install tree in a context of its own (nothing else is sent to the engine).
  ctx=$WORK/context
  mkdir -p "$ctx"
  cmake --install "$BUILD" --prefix "$ctx/doblab" >"$WORK/install.log" 2>&1 ||
    { tail -20 "$WORK/install.log" >&2; fail "cmake --install $BUILD failed"; }
  cp "$ROOT/docker/Dockerfile.prebuilt" "$ctx/Dockerfile"
  cp "$ROOT/docker/doblab-node.sh" "$ROOT/docker/install-runtime.sh" "$ctx/"
  say "building $IMAGE from the host build's install tree (docker/Dockerfile.prebuilt, BASE_IMAGE=$BASE)"
  timeout 900 "$DOCKER" build -f "$ctx/Dockerfile" --build-arg "BASE_IMAGE=$BASE" \
    --add-host "$mirror_host:$mirror_ip" -t "$IMAGE" "$ctx" >"$WORK/build.log" 2>&1 ||
    { tail -30 "$WORK/build.log" >&2; fail "docker build (prebuilt) failed"; }
else
  say "building $IMAGE from source (docker/Dockerfile, legacy builder, BASE_IMAGE=$BASE, --add-host $mirror_host:$mirror_ip)"
  # uPlot from the host build (same web/package-lock.json): a container build may not reach the
  # npm registry (a TLS-intercepting proxy's CA is the host's only).
  uplot_args=()
  if [ -f "$BUILD/web/node_modules/uplot/dist/uPlot.iife.min.js" ]; then
    rm -rf "$ROOT/web/.uplot-dist" && mkdir -p "$ROOT/web/.uplot-dist"
    cp "$BUILD/web/node_modules/uplot/dist/uPlot.iife.min.js" "$BUILD/web/node_modules/uplot/dist/uPlot.min.css" \
       "$ROOT/web/.uplot-dist/"
    uplot_args=(--build-arg "UPLOT_DIR=/src/web/.uplot-dist")
fi
timeout 1200 "$DOCKER" build -f "$ROOT/docker/Dockerfile" --build-arg "BASE_IMAGE=$BASE" "${uplot_args[@]}" \
  --add-host "$mirror_host:$mirror_ip" --add-host "$npm_host:$npm_ip" -t "$IMAGE" "$ROOT" >"$WORK/build.log" 2>&1 ||
  { tail -30 "$WORK/build.log" >&2; fail "docker build failed"; }
fi
say "image $IMAGE: $("$DOCKER" image inspect -f '{{.Size}}' "$IMAGE" | awk '{printf "%.0f MB", $1 / 1e6}')," \
    "base $BASE: $("$DOCKER" image inspect -f '{{.Size}}' "$BASE" | awk '{printf "%.0f MB", $1 / 1e6}')"

# ---------------------------------------------------------------- run: three containers
mkdir -p "$WORK/results"
say "docker-compose up: plant, controller, monitor on 198.51.100.0/28 (duration=$DURATION)"
run_start=$(date +%s.%N)
set +e
(cd "$ROOT/docker" && DOBLAB_IMAGE=$IMAGE DOBLAB_RESULTS=$WORK/results DOBLAB_SET="duration=$DURATION network.domain=$DOMAIN" \
  timeout 300 docker-compose -p "$PROJECT" -f compose.yaml up --no-build --abort-on-container-exit \
  --exit-code-from monitor) >"$WORK/compose.log" 2>&1
up_rc=$?
set -e
run_end=$(date +%s.%N)
grep -E "doblab-(plant|controller|monitor|node)|samples" "$WORK/compose.log" | sed 's/^/  /' | head -30
if [ "$up_rc" -ne 0 ]; then
  tail -40 "$WORK/compose.log" >&2
  echo "the monitor's run directory:" >&2
  ls -l "$WORK/results/run" >&2 || true
  tail -5 "$WORK/results/run/events.jsonl" >&2 || true
  fail "docker-compose up exited $up_rc"
fi
say "compose run took $(awk "BEGIN {printf \"%.1f\", $run_end - $run_start}") s"

# The loop crossed the container network: the plant sent at least one packet per state sample.
plant_tx=$(grep -o 'doblab-node: plant eth0 rx_packets [0-9]* tx_packets [0-9]*' "$WORK/compose.log" | awk '{print $NF}' | tail -1)
[ -n "$plant_tx" ] || fail "the plant container did not report its eth0 counters"
[ "$plant_tx" -ge 2000 ] || fail "the plant container sent $plant_tx packets, fewer than its 2000 state samples"
say "plant container eth0: $plant_tx packets sent"

# ---------------------------------------------------------------- the check
"$BUILD/doblab" simulate "$ROOT/config/paper/fig6_regulation.yaml" --set "duration=$DURATION" \
  --out "$WORK/sim" >/dev/null
got="$WORK/results/run/trajectory.csv"
[ -s "$got" ] || fail "the monitor wrote no $got"
rows=$(($(wc -l < "$got") - 1))
cmp -s "$got" "$WORK/sim/trajectory.csv" ||
  fail "the three-container lockstep run differs from doblab simulate ($(cmp "$got" "$WORK/sim/trajectory.csv" | head -1))"
say "PASS: three-container lockstep trajectory ($rows samples) == doblab simulate, byte for byte"

# ---------------------------------------------------------------- the same through a Discovery Server
# docker/compose.discovery.yaml: a fourth container runs `doblab discovery-server`; the nodes get
# only its address (no peer lists), and their overrides one per line (DOBLAB_SET's line form).
compose_down
say "docker-compose up with a discovery-server service (docker/compose.discovery.yaml)"
set +e
(cd "$ROOT/docker" && DOBLAB_IMAGE=$IMAGE DOBLAB_RESULTS=$WORK/results DOBLAB_RUN=run-discovery \
  DOBLAB_SET="duration=$DURATION
network.domain=$DOMAIN" \
  timeout 300 docker-compose -p "$PROJECT" -f compose.yaml -f compose.discovery.yaml up --no-build \
  --abort-on-container-exit --exit-code-from monitor) >"$WORK/compose-discovery.log" 2>&1
up_rc=$?
set -e
grep -E "doblab-(plant|monitor): (wrote|done)|discovery-server|initialPeers" "$WORK/compose-discovery.log" | sed 's/^/  /' | head -10
[ "$up_rc" -eq 0 ] || { tail -40 "$WORK/compose-discovery.log" >&2; fail "docker-compose up with the discovery server exited $up_rc"; }
grep -q "discovery server 198.51.100.5:11811" "$WORK/compose-discovery.log" ||
  fail "the nodes' profiles did not name the discovery server"
cmp -s "$WORK/results/run-discovery/trajectory.csv" "$WORK/sim/trajectory.csv" ||
  fail "the lockstep run through the discovery server differs from doblab simulate"
say "PASS: three containers through a Discovery Server, no peer lists: trajectory == doblab simulate, byte for byte"

if [ -z "$EXISTING" ] && [ "$NESTED" != 1 ] && [ "$FROM_SOURCE" -eq 0 ]; then
  # The same test beside an engine that is already running (ours): it must use it as it is.
  compose_down
  daemon_before=$(cat /etc/docker/daemon.json 2>/dev/null | md5sum)
  say "again, beside the engine already running (pid $dockerd_pid, DOCKER_HOST=$DOCKER_HOST)"
  DOBLAB_DOCKER_TEST_NESTED=1 DOCKER_HOST=$DOCKER_HOST BUILD=$BUILD timeout 900 bash "$0" ||
    fail "the docker test beside an already running engine failed"
  kill -0 "$dockerd_pid" 2>/dev/null || fail "the test beside the running engine stopped that engine"
  [ "$(cat /etc/docker/daemon.json 2>/dev/null | md5sum)" = "$daemon_before" ] ||
    fail "the test beside the running engine changed /etc/docker/daemon.json"
  say "PASS: beside an already running engine, left running and unconfigured"
fi

if [ "$BENCH" -eq 1 ]; then
  # The bench's project needs the same subnet: remove this one's network first.
  compose_down
  say "bench: docker/bench-compose.sh"
  DOBLAB_IMAGE=$IMAGE DOCKER=$DOCKER timeout 900 bash "$ROOT/docker/bench-compose.sh" ||
    fail "docker/bench-compose.sh failed"
fi
