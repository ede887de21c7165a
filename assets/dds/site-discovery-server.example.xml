<?xml version="1.0" encoding="UTF-8" ?>
<!--
  HSC Trainer — EXAMPLE site-network profile (not the default; never used by tests).
  For a robot PC and an operator PC on a dedicated site network, with a Fast DDS Discovery
  Server (package fastdds-tools) instead of multicast discovery:

    robot PC:     fastdds discovery -i 0 -l 192.168.10.2 -p 11811
                  nact3d-device --profile site-discovery-server.xml --domain 0
    operator PC:  hsc ... with the same profile file

  Copy this file, replace 192.168.10.2 with the robot PC's address on the site network and
  192.168.10.3 in the whitelist with each machine's own address on that network, and have
  the site's network administrator review it. The server prefix below is the one
  `fastdds discovery -i 0` uses. Add DDS Security (governance/permissions) before any network
  that is not physically closed.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>hsc_site_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <!-- This machine's address on the site network (one line per allowed interface). -->
          <address>192.168.10.3</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="hsc_site_client" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>hsc_site_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>192.168.10.2</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <leaseDuration>
              <sec>5</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
