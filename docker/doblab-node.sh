#!/bin/sh
# The container entry point: one doblab node on this container's address.
#   doblab-node plant|controller|monitor [node options...]
# Environment:
#   DOBLAB_SELF      this container's IPv4 address (required unless DOBLAB_PROFILE)
#   DOBLAB_PEERS     the other nodes' addresses, comma-separated (required unless
#                    DOBLAB_DISCOVERY_SERVER or DOBLAB_PROFILE)
#   DOBLAB_DISCOVERY_SERVER  ADDR[:PORT] of a Fast DDS Discovery Server (`doblab discovery-server`):
#                    the profile discovers through it instead of DOBLAB_PEERS
#   DOBLAB_PROFILE   a Fast DDS XML profile to use as it is (none is written then)
#   DOBLAB_SCENARIO  scenario file (default: the baked-in paper Fig. 6 regulation case)
#   DOBLAB_SET       key.path=value overrides for every node: one per line (a value may hold
#                    spaces; a YAML block `DOBLAB_SET: |` in compose), or space-separated on one line
#   DOBLAB_LINGER    seconds a plant or controller that ended well stays up (default 20), so
#                    that the monitor, which ends last, decides `--exit-code-from monitor`
# Writes a UDP-only host profile with `doblab profile` (containers must not try shared memory
# across each other), runs the node on it, then prints the packet counters of eth0.
set -eu
node=${1:?usage: doblab-node plant|controller|monitor [node options...]}
shift
case "$node" in
  plant|controller|monitor) ;;
  *) echo "doblab-node: unknown node '$node' (expected plant, controller or monitor)" >&2; exit 2 ;;
esac
scenario=${DOBLAB_SCENARIO:-/opt/doblab/share/doblab/config/paper/fig6_regulation.yaml}
if [ -n "${DOBLAB_PROFILE:-}" ]; then
  profile=$DOBLAB_PROFILE
else
  : "${DOBLAB_SELF:?doblab-node: set DOBLAB_SELF to this container's IPv4 address (or DOBLAB_PROFILE)}"
  profile=/tmp/doblab-host.xml
  if [ -n "${DOBLAB_DISCOVERY_SERVER:-}" ]; then
    doblab profile --udp-only --self "$DOBLAB_SELF" --discovery-server "$DOBLAB_DISCOVERY_SERVER" --out "$profile"
  else
    : "${DOBLAB_PEERS:?doblab-node: set DOBLAB_PEERS to the other nodes' addresses, comma-separated (or DOBLAB_DISCOVERY_SERVER)}"
    doblab profile --udp-only --self "$DOBLAB_SELF" --peer "$DOBLAB_PEERS" --out "$profile"
  fi
fi

# Positional parameters become: --config FILE --set k=v ... --set network.profile=FILE options...
overrides=${DOBLAB_SET:-}
nl='
'
set -- --config "$scenario" "$@"
case "$overrides" in
  *"$nl"*)  # one override per line, spaces kept; blank lines skipped
    while IFS= read -r kv; do
      [ -n "$kv" ] && set -- "$@" --set "$kv"
    done <<OVERRIDES
$overrides
OVERRIDES
    ;;
  *)
    for kv in $overrides; do
      set -- "$@" --set "$kv"
    done
    ;;
esac
set -- "$@" --set "network.profile=$profile"

rc=0
"doblab-$node" "$@" || rc=$?
# What crossed this container's network interface (the loop's samples, discovery, telemetry).
if [ -r /sys/class/net/eth0/statistics/tx_packets ]; then
  echo "doblab-node: $node eth0 rx_packets $(cat /sys/class/net/eth0/statistics/rx_packets)" \
       "tx_packets $(cat /sys/class/net/eth0/statistics/tx_packets)"
fi
if [ "$rc" -eq 0 ] && [ "$node" != monitor ]; then
  sleep "${DOBLAB_LINGER:-20}"
fi
exit "$rc"
