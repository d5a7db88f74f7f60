<?xml version="1.0" encoding="UTF-8" ?>
<!-- doblab default DDS profile (docs/design.md §4): loopback only.
     UDPv4 bound to 127.0.0.1 (interface whitelist) + shared memory, unicast discovery with the
     initial peer 127.0.0.1, no multicast, short initial announcements so that discovery does not
     stall ~3 s at the default announcement period.
     maxInitialPeersRange 32: the initial peer 127.0.0.1 is probed for participant ids 0-31, so
     at least 16 participants (ours and others) can share a domain on one host.
     Lease 1.5 s, announced every 0.25 s: a killed or stopped node is seen gone within ~1.5 s
     (lockstep waits for a slow peer until then; a pause shorter than the lease changes nothing). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>doblab_udp_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>doblab_shm</transport_id>
        <type>SHM</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="doblab_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>doblab_shm</transport_id>
          <transport_id>doblab_udp_loopback</transport_id>
        </userTransports>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>20000000</nanosec></period>
            </initialAnnouncements>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
            <leaseDuration><sec>1</sec><nanosec>500000000</nanosec></leaseDuration>
          </discovery_config>
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
