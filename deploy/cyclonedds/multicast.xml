<?xml version="1.0" encoding="UTF-8"?>
<!-- deploy/dds-config multicast --interface ${FP_DDS_INTERFACE} -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface name="${FP_DDS_INTERFACE}"/></Interfaces>
    </General>
    <Discovery>
      <LeaseDuration>5s</LeaseDuration>
      <SPDPInterval>1s</SPDPInterval>
    </Discovery>
  </Domain>
</CycloneDDS>
