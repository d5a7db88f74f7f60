<?xml version="1.0" encoding="UTF-8" ?>
<!-- Cyclone DDS 0.10 configuration for an outside client of a doblab run on this host
     (docs/topics.md), the counterpart of config/dds/loopback.xml: loopback only, no multicast.
     Interfaces: without it Cyclone takes the first non-loopback interface and never finds
     doblab's participants (they listen on 127.0.0.1 only). Discovery is unicast to 127.0.0.1:
     MaxAutoParticipantIndex 32 makes Cyclone probe participant indices 0-31, the range doblab's
     Fast DDS profile probes (maxInitialPeersRange 32), and ParticipantIndex auto takes the lowest
     free index, i.e. the well-known ports 7400 + 250 d + 10 + 2 i (discovery) and + 11 + 2 i
     (data) that Fast DDS probes (the default, none, uses ephemeral ports), so each side finds
     the other whichever starts first. Lease 2 s: a doblab node sees a killed outsider gone soon
     after.
     Use: CYCLONEDDS_URI=file://$PWD/tests/cyclone/loopback.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <LeaseDuration>2s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
