# Identifying a real pan-tilt unit with identifier_node (docs/nodes.md, "Your own robot").
#
# The robot publishes
#   /pan_tilt/cmd   sensor_msgs/JointState  commanded angles, names pan_cmd, tilt_cmd [rad]
#   /joint_states   sensor_msgs/JointState  measured joints, names pan, tilt (position [rad],
#                                           velocity [rad/s])
# and the two-channel tracking model (eqs 31-34, config/models/tracking.yaml) is read as:
#   channel 1 (pan):  g  = pan command, y = pan position, x = pan velocity (its inner state,
#                     x' = -a_x x + b_x (g - y), eq 31)
#   channel 2 (tilt): g1 = tilt command, y1 = tilt position (the cross-connection, eq 32)
# Change the joint names and the meaning of each signal to your plant's; the model's
# signals are listed by `identifier_node --ros-args -p model:=tracking` in its start line.
#
# Run (any namespace: the /** key matches identifier_node under every namespace):
#   identifier_node --ros-args --params-file config/examples/pan_tilt.yaml
# Offline, from a bag the robot recorded, the same mapping and the same alignment:
#   tcs-identify robot_bag --model tracking --sources config/examples/pan_tilt.yaml
# Save the estimates (and resume after a restart through initial_estimates below):
#   ros2 service call /identifier_node/save std_srvs/srv/Trigger
/**/identifier_node:
  ros__parameters:
    model: tracking                 # the identification model (shipped name or file path)
    source:                         # model signal -> topic, message type, field
      g:  {topic: /pan_tilt/cmd, type: sensor_msgs/msg/JointState, field: pan_cmd}
      g1: {topic: /pan_tilt/cmd, type: sensor_msgs/msg/JointState, field: tilt_cmd}
      x:  {topic: /joint_states, type: sensor_msgs/msg/JointState, field: pan.velocity}
      y:  {topic: /joint_states, type: sensor_msgs/msg/JointState, field: pan.position}
      y1: {topic: /joint_states, type: sensor_msgs/msg/JointState, field: tilt.position}
    align:
      master: /joint_states         # time base: one sample per measured joint state
      max_age: 0.05                 # [s] commands farther than this from a sample: rejected
      max_wait: 1.0                 # [s] of stamps to wait for a late command, then rejected
    qos:
      profile: sensor_data          # joint_states is BEST_EFFORT on many robots; reliable else
      depth: 1000                   # queue of each subscription
    save_path: ~/.ros/tcs_identifier/pan_tilt.yaml   # where ~/save writes
    initial_estimates: ''           # '' = start afresh; the save_path file = resume from it
    initial_estimates_state: true   # resume with the saved filter and law state too
    publish_every: 10               # outputs after every 10th sample (less traffic)
    lock_parameters: false          # true on a shared network: every parameter fixed at start
    services: {reset: true, enable_adaptation: true, save: true}   # false: not offered (docs/security.md)
