#!/usr/bin/env bash
# Lockstep rate across containers against the bare Fast DDS ping-pong across the same two
# containers, in the same run ("Performance"; target ratio >= 0.9).
#
#   1. docker/compose.yaml runs plant, controller and monitor (paper Fig. 6 regulation case,
#      lockstep, DURATION s simulated) on 198.51.100.0/28; the rate is the plant's
#      steps_per_second from the monitor's summary.json.
#   2. While the plant and controller containers linger, `docker exec` runs doblab-pingpong
#      --role ping in the plant container and --role pong in the controller container on the
#      same UDP-only host profiles (DOBLAB_DDS_PROFILE) and the loop's QoS (best effort, the
#      scenarios' network.lockstep_qos default), COUNT exchanges.
#   3. Prints both rates and their ratio; repeats REPS times and reports the medians (the ratio's
#      median is over the per-run ratios, each from one pair of runs minutes apart at most).
#
# Needs a running engine (DOCKER_HOST) and the image (DOBLAB_IMAGE, default doblab:latest):
# scripts/docker-test.sh --bench provides both and tears them down afterwards.
# usage: docker/bench-compose.sh [DURATION=1] [REPS=5]
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
DURATION=${1:-1}
REPS=${2:-5}
COUNT=$(awk "BEGIN {printf \"%d\", $DURATION / 1e-4}")  # as many exchanges as loop samples
IMAGE=${DOBLAB_IMAGE:-doblab:latest}
PROJECT=doblabbench
DOCKER=${DOCKER:-docker}
WORK=$(mktemp -d /tmp/doblab-bench-compose.XXXXXX)

compose() {
  (cd "$HERE" && DOBLAB_IMAGE=$IMAGE DOBLAB_RESULTS=$WORK/results DOBLAB_LINGER=300 \
    DOBLAB_SET="duration=$DURATION network.domain=160" timeout 300 docker-compose -p "$PROJECT" -f compose.yaml "$@")
}
cleanup() {
  compose down --remove-orphans -t 2 >/dev/null 2>&1 || true
  rm -rf "$WORK"
}
trap cleanup EXIT

json_field() {  # FILE-or-STRING  python-expression-on-j
  python3 -c "import json,sys; j=json.loads(sys.argv[1]); print($2)" "$1"
}

loop_rates=()
base_rates=()
ratios=()
for rep in $(seq 1 "$REPS"); do
  rm -rf "$WORK/results"
  mkdir -p "$WORK/results"
  compose up -d --no-build >"$WORK/up.log" 2>&1 || { cat "$WORK/up.log" >&2; echo "FAIL: bench-compose: compose up" >&2; exit 1; }
  monitor=$(compose ps -q monitor)
  plant=$(compose ps -q plant)
  controller=$(compose ps -q controller)
  rc=$(timeout 300 "$DOCKER" wait "$monitor")
  [ "$rc" -eq 0 ] || { compose logs --tail 20; echo "FAIL: bench-compose: monitor exited $rc" >&2; exit 1; }
  loop=$(json_field "$(cat "$WORK/results/run/summary.json")" 'j["plant"]["steps_per_second"]')

  env=(env DOBLAB_DDS_PROFILE=/tmp/doblab-host.xml)
  common=(--mode lockstep --qos best_effort --domain 161 --count "$COUNT" --warmup 200 --timeout 120)
  "$DOCKER" exec -d "$controller" "${env[@]}" doblab-pingpong --role pong "${common[@]}"
  ping=$(timeout 150 "$DOCKER" exec "$plant" "${env[@]}" doblab-pingpong --role ping "${common[@]}" 2>/dev/null | tail -1)
  base=$(json_field "$ping" 'j["exchanges_per_second"]')
  compose down --remove-orphans -t 2 >/dev/null 2>&1

  ratio=$(awk "BEGIN {printf \"%.3f\", $loop / $base}")
  loop_rates+=("$loop")
  base_rates+=("$base")
  ratios+=("$ratio")
  printf 'bench-compose rep %d: lockstep %.0f steps/s across containers, bare ping-pong %.0f exchanges/s, ratio %s\n' \
    "$rep" "$loop" "$base" "$ratio"
done

median() { printf '%s\n' "$@" | sort -g | awk '{v[NR] = $1} END {print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2)}'; }
printf 'bench-compose: medians of %d runs (%d samples / exchanges each): lockstep %.0f steps/s, bare ping-pong %.0f exchanges/s, ratio %s (median of the per-run ratios; target >= 0.9)\n' \
  "$REPS" "$COUNT" "$(median "${loop_rates[@]}")" "$(median "${base_rates[@]}")" "$(median "${ratios[@]}")"
