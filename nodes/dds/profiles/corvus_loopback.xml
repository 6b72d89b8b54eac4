<?xml version="1.0" encoding="UTF-8"?>
<!--
  corvus default DDS participant profile (DESIGN.md, "Network confinement").

  Every corvus participant is created from the participant profile named "corvus_participant".
  This file is compiled into libcorvus_dds and loaded from memory, so no node needs it at run time.
  A different file may be selected explicitly (ParticipantOptions::profile_path, or the
  CORVUS_DDS_PROFILE environment variable) for opt-in multi-host runs; it must define a
  participant profile with the same name.

  What this profile guarantees: nothing is ever sent to, or listened for on, a non-loopback address.
    - useBuiltinTransports=false: the stock UDPv4 transport (which uses every interface) is never
      created; only the two user transports below exist.
    - corvus_shm: shared memory, used for user data between participants on this host.
    - corvus_udp_loopback: UDPv4 restricted by its interface whitelist to 127.0.0.1. It carries
      discovery (metatraffic) and is the fallback for user data.
    - No multicast anywhere: the metatraffic unicast locator list is given explicitly (127.0.0.1),
      which stops Fast DDS from adding its default discovery multicast locator (239.255.0.1); the
      metatraffic and default multicast lists are left empty; the default unicast list is left
      empty so Fast DDS fills it from the two transports (one SHM locator, one 127.0.0.1 locator).
    - Discovery reaches other participants through the loopback initial peer 127.0.0.1 (ports are
      derived from the domain id for participant ids 0 .. maxInitialPeersRange-1) instead of
      multicast.
  tests/integration/dds_layer_test.cpp checks all of this on a live participant.
-->
<dds>
  <profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>corvus_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>corvus_udp_loopback</transport_id>
        <type>UDPv4</type>
        <!-- Announcements go to this many participant ids per initial peer: enough for a node
             graph plus inspection tools (corvus topic, corvus bag) on one domain. -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <!-- TTL 1 (the default): belt and braces; the whitelist already keeps every socket on lo. -->
        <TTL>1</TTL>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="corvus_participant">
      <rtps>
        <name>corvus</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>corvus_shm</transport_id>
          <transport_id>corvus_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <!-- A participant that stops announcing is dropped after 10 s (default 20 s). Node
                 death is detected faster by the heartbeat topic's liveliness and deadline. -->
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>2</sec>
            </leaseAnnouncement>
          </discovery_config>
          <!-- Discovery listens on loopback only. Giving this list suppresses the default
               metatraffic multicast locator. The port is computed from the domain id. -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <!-- Discovery announcements go to loopback only (no multicast initial peer). -->
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
