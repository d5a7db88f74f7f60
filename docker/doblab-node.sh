#!/bin/sh
# The container entry point: one doblab node on this container's address.
#   doblab-node plant|controller|monitor [node options...]
# Environment:
#   DOBLAB_SELF      this container's IPv4 address (required)
#   DOBLAB_PEERS     the other nodes' addresses, comma-separated (required)
#   DOBLAB_SCENARIO  scenario file (default: the baked-in paper Fig. 6 regulation case)
#   DOBLAB_SET       space-separated key.path=value overrides for every node, e.g. "duration=0.2"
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
: "${DOBLAB_SELF:?doblab-node: set DOBLAB_SELF to this container's IPv4 address}"
: "${DOBLAB_PEERS:?doblab-node: set DOBLAB_PEERS to the other nodes' addresses, comma-separated}"
scenario=${DOBLAB_SCENARIO:-/opt/doblab/share/doblab/config/paper/fig6_regulation.yaml}
profile=/tmp/doblab-host.xml
doblab profile --udp-only --self "$DOBLAB_SELF" --peer "$DOBLAB_PEERS" --out "$profile"

# Positional parameters become: --config FILE --set k=v ... --set network.profile=FILE options...
overrides=${DOBLAB_SET:-}
set -- --config "$scenario" "$@"
for kv in $overrides; do
  set -- "$@" --set "$kv"
done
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
