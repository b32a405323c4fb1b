<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS 2.14 profile that keeps all DDS traffic on this machine:
  UDPv4 bound to 127.0.0.1 only, shared memory, no multicast, initial peer 127.0.0.1.
  Use it with FASTRTPS_DEFAULT_PROFILES_FILE=<this file>; do not combine it with
  ROS_AUTOMATIC_DISCOVERY_RANGE.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>tcs_loopback_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>tcs_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="tcs_loopback_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>tcs_loopback_udp</transport_id>
          <transport_id>tcs_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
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
