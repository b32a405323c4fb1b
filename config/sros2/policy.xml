<?xml version="1.0" encoding="UTF-8"?>
<!--
  Copyright 2026 tcs_identifier developers
  Licensed under the Apache License, Version 2.0.

  SROS2 access-control policy (sros2 policy format 0.2.0) for the package's nodes in the
  root namespace: each enclave may publish, subscribe and serve exactly what its node does
  (docs/security.md, "SROS2"; test/test_sros2_policy.py checks it against the nodes).
  Relative names take the profile's ns, "~/" the node's own name: for a namespace such as
  /robot1 set ns="/robot1". Generate the DDS permissions with
      ros2 security create_permission KEYSTORE /tcs_identifier/identifier_node config/sros2/policy.xml
  (sros2 is not installable from PyPI: it comes with a ROS 2 installation).
  Request permissions (who may call a service) belong to the callers' enclaves: give
  no other enclave "request" on ~/set_parameters, ~/reset, ~/enable_adaptation, ~/save.
-->
<policy version="0.2.0">
  <enclaves>
    <enclave path="/tcs_identifier/identifier_node">
      <profiles>
        <profile ns="/" node="identifier_node">
          <topics subscribe="ALLOW">
            <topic>signals</topic>
            <topic>/clock</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>estimates</topic>
            <topic>parameters</topic>
            <topic>prediction_errors</topic>
            <topic>model_outputs</topic>
            <topic>/diagnostics</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/reset</service>
            <service>~/enable_adaptation</service>
            <service>~/save</service>
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/tcs_identifier/managed_identifier_node">
      <profiles>
        <profile ns="/" node="identifier_node">
          <topics subscribe="ALLOW">
            <topic>signals</topic>
            <topic>/clock</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>estimates</topic>
            <topic>parameters</topic>
            <topic>prediction_errors</topic>
            <topic>model_outputs</topic>
            <topic>/diagnostics</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
            <topic>~/transition_event</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/reset</service>
            <service>~/enable_adaptation</service>
            <service>~/save</service>
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
            <service>~/change_state</service>
            <service>~/get_available_states</service>
            <service>~/get_available_transitions</service>
            <service>~/get_state</service>
            <service>~/get_transition_graph</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/tcs_identifier/plant_node">
      <profiles>
        <profile ns="/" node="plant_node">
          <topics publish="ALLOW">
            <topic>signals</topic>
            <topic>true_parameters</topic>
            <topic>/clock</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/reset</service>
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>
