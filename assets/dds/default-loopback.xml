<?xml version="1.0" encoding="UTF-8" ?>
<!--
  HSC Trainer — the default DDS profile of the app and nact3d-device: loopback only.
  Transport: UDPv4 bound to 127.0.0.1 only (interface whitelist). No built-in transports, so
  nothing binds a wildcard address. No shared memory and no data sharing: Fast DDS 2.9's
  shared-memory segments are guarded by interprocess mutexes that a killed peer leaves locked,
  and the survivor then throws (or aborts) "Interprocess mutex timeout when locking"; a dying
  device must never take the station down (device/dds/README.md, "Profiles"). Discovery is unicast: the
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
    </transport_descriptors>

    <participant profile_name="hsc_loopback" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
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

    <data_writer profile_name="hsc_loopback_writer" is_default_profile="true">
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="hsc_loopback_reader" is_default_profile="true">
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
