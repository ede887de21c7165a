<?xml version="1.0" encoding="UTF-8" ?>
<!--
  HSC Trainer — the default DDS profile of the app and nact3d-device: loopback only.
  Transports: UDPv4 bound to 127.0.0.1 only (interface whitelist) and shared memory. No
  built-in transports, so nothing binds a wildcard address. Discovery is unicast: the
  metatraffic unicast list replaces the default multicast one, and remote participants are
  found through the initial peers on 127.0.0.1. Nothing using this profile sends a packet off
  this host. The robot PC on a site network uses an explicit profile instead (see
  site-discovery-server.example.xml). The domain id comes from the command line.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>hsc_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>hsc_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="hsc_loopback" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>hsc_shm</transport_id>
          <transport_id>hsc_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <leaseDuration>
              <sec>5</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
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
