<?xml version="1.0" encoding="UTF-8"?>
<!-- deploy/dds-config unicast --interface ${FP_DDS_INTERFACE} -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface name="${FP_DDS_INTERFACE}"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="range-predictor"/>
        <Peer address="range-predictor-standby"/>
        <Peer address="range-safety"/>
        <Peer address="range-route"/>
        <Peer address="range-telemetry"/>
      </Peers>
      <LeaseDuration>5s</LeaseDuration>
      <SPDPInterval>1s</SPDPInterval>
    </Discovery>
  </Domain>
</CycloneDDS>
