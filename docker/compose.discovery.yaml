# doblab's three nodes discovering each other through a Fast DDS Discovery Server instead of peer
# lists: an override of compose.yaml that adds the server as a fourth service (198.51.100.5,
# `doblab discovery-server`) and gives every node only the server's address
# (DOBLAB_DISCOVERY_SERVER, docker/doblab-node.sh; no DOBLAB_PEERS). The same on several hosts:
# every host's nodes name the one server.
#   docker-compose -f docker/compose.yaml -f docker/compose.discovery.yaml up \
#     --abort-on-container-exit --exit-code-from monitor
version: "2.4"

x-discovery: &discovery
  DOBLAB_DISCOVERY_SERVER: 198.51.100.5:11811
  DOBLAB_PEERS: ""

services:
  discovery:
    image: ${DOBLAB_IMAGE:-doblab:latest}
    init: true
    entrypoint: ["doblab", "discovery-server", "--listen", "198.51.100.5:11811"]
    networks:
      loop:
        ipv4_address: 198.51.100.5

  plant:
    depends_on: [discovery]
    environment: *discovery
  controller:
    depends_on: [discovery]
    environment: *discovery
  monitor:
    depends_on: [discovery]
    environment: *discovery
