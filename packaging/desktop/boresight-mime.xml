<?xml version="1.0" encoding="UTF-8"?>
<!-- File types of boresight: saved sessions of boresight-studio and flight manifests. -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-boresight-session+json">
    <comment>boresight calibration session</comment>
    <sub-class-of type="application/json"/>
    <glob pattern="*.bsession.json"/>
    <magic priority="60">
      <match type="string" value="&quot;boresight-session&quot;" offset="0:256"/>
    </magic>
    <icon name="boresight"/>
  </mime-type>
  <mime-type type="application/x-boresight-flight+yaml">
    <comment>boresight flight manifest</comment>
    <sub-class-of type="application/x-yaml"/>
    <glob pattern="flight.yaml"/>
    <glob pattern="*.flight.yaml"/>
    <magic priority="60">
      <match type="string" value="boresight_flight:" offset="0:512"/>
    </magic>
    <icon name="boresight"/>
  </mime-type>
</mime-info>
