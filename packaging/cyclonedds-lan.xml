<?xml version="1.0" encoding="UTF-8"?>
<!-- An example Cyclone DDS config for a robot on a team network, without multicast: replace the
     interface name and the peer addresses by the team's. List every robot's address (this one's too,
     so that rmxctl on this host finds its own daemon). Give the file to rmxd as "dds_config" in its
     config (a path) or in CYCLONEDDS_URI, and the same file to rmxctl (its dds-config option). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="eth0" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>61440B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="ROBOT-A-ADDRESS"/>
        <Peer address="ROBOT-B-ADDRESS"/>
        <Peer address="ROBOT-C-ADDRESS"/>
      </Peers>
    </Discovery>
    <Internal>
      <Watermarks>
        <WhcHigh>16MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
