# doblab's three nodes in three containers (docs/design.md §10), one service per node on a bridge
# network with fixed addresses in 198.51.100.0/28 (TEST-NET-2, documentation addresses). Each
# container writes its UDP-only host profile with `doblab profile` at start (docker/doblab-node.sh).
# Format 2.4, so that Debian's docker-compose 1.29 and compose v2 both read it.
#   docker-compose -f docker/compose.yaml up --abort-on-container-exit --exit-code-from monitor
# Results: the monitor's run directory, ${DOBLAB_RESULTS:-./results}/${DOBLAB_RUN:-run} (next to
# this file by default). Variables: DOBLAB_IMAGE, BASE_IMAGE, DOBLAB_SCENARIO (a path inside the
# container; ../config is mounted at /scenarios), DOBLAB_SET ("key=value key=value" for all nodes),
# DOBLAB_LINGER (docker/doblab-node.sh), DOBLAB_PKI (the PKI directory mounted at /pki, default
# ./pki next to this file; docs/security.md).
version: "2.4"

x-node: &node
  image: ${DOBLAB_IMAGE:-doblab:latest}
  init: true  # signals reach the node script; it is not PID 1
  volumes:
    - ../config:/scenarios:ro
    - ${DOBLAB_RESULTS:-./results}:/results
    # DDS Security (docs/security.md): the PKI of scripts/make-pki.sh, read-only; used when
    # DOBLAB_SET has network.security.enabled=true network.security.pki_dir=/pki
    - ${DOBLAB_PKI:-./pki}:/pki:ro
  environment: &env
    DOBLAB_SCENARIO: ${DOBLAB_SCENARIO:-/opt/doblab/share/doblab/config/paper/fig6_regulation.yaml}
    DOBLAB_SET: ${DOBLAB_SET:-}
    DOBLAB_LINGER: ${DOBLAB_LINGER:-20}

services:
  plant:
    <<: *node
    build:
      context: ..
      dockerfile: docker/Dockerfile
      args:
        BASE_IMAGE: ${BASE_IMAGE:-debian:bookworm}
    command: ["plant", "--match-timeout", "60"]
    environment:
      <<: *env
      DOBLAB_SELF: 198.51.100.2
      DOBLAB_PEERS: 198.51.100.3,198.51.100.4
    networks:
      loop:
        ipv4_address: 198.51.100.2

  controller:
    <<: *node
    command: ["controller", "--match-timeout", "60"]
    environment:
      <<: *env
      DOBLAB_SELF: 198.51.100.3
      DOBLAB_PEERS: 198.51.100.2,198.51.100.4
    networks:
      loop:
        ipv4_address: 198.51.100.3

  monitor:
    <<: *node
    command: ["monitor", "--match-timeout", "60", "--out", "/results/${DOBLAB_RUN:-run}"]
    environment:
      <<: *env
      DOBLAB_SELF: 198.51.100.4
      DOBLAB_PEERS: 198.51.100.2,198.51.100.3
    networks:
      loop:
        ipv4_address: 198.51.100.4

networks:
  loop:
    driver: bridge
    ipam:
      config:
        - subnet: 198.51.100.0/28
          gateway: 198.51.100.1
