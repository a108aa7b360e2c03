<?xml version="1.0" encoding="UTF-8"?>
<!-- The team's Cyclone DDS config inside the compose network: the container's eth0, no multicast,
     the three robots' service names as unicast peers (each container lists itself too, so that
     rmxctl in it finds its own daemon). -->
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
        <Peer address="robot-a"/>
        <Peer address="robot-b"/>
        <Peer address="robot-c"/>
      </Peers>
    </Discovery>
    <Internal>
      <Watermarks>
        <WhcHigh>16MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
