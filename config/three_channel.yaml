# ROS 2 parameter file for the described system three_channel (config/systems/three_channel.yaml,
# docs/systems.md), usable as --params-file for BOTH nodes:
#   plant_node      --ros-args --params-file config/three_channel.yaml
#   identifier_node --ros-args --params-file config/three_channel.yaml
# The plant is built from the description; the identifier runs its generated model
# (config/models/three_channel.yaml, written by `tcs-model generate three_channel`).
# Every parameter is described in docs/nodes.md; doubles need a decimal point.
/**/plant_node:
  ros__parameters:
    system: three_channel       # a described system (docs/systems.md) (read-only)
    rate: 100.0                 # samples per second [Hz] (read-only)
    time_scale: 1.0             # simulated s per wall-clock s
    duration: 0.0               # stop after this many simulated s; 0.0 = run until stopped
    noise_std: 0.0              # std of the Gaussian noise added to every published signal
    seed: 0                     # seed of that noise; -1 = a different stream every run
    max_step: 0.001             # largest RK4 substep of the simulation [s]
    # True plant parameters: the description's values (a change restarts the plant).
    a11: 1.0                    # physical parameter of config/systems/three_channel.yaml
    b11: 1.5                    # physical parameter of config/systems/three_channel.yaml
    a12: 2.0                    # physical parameter of config/systems/three_channel.yaml
    b12: 3.0                    # physical parameter of config/systems/three_channel.yaml
    a13: 0.8                    # physical parameter of config/systems/three_channel.yaml
    km: 2.0                     # physical parameter of config/systems/three_channel.yaml
    ks: 0.6                     # physical parameter of config/systems/three_channel.yaml
    a2: 1.5                     # physical parameter of config/systems/three_channel.yaml
    b2: 2.0                     # physical parameter of config/systems/three_channel.yaml
    d31: 0.4                    # physical parameter of config/systems/three_channel.yaml
    d12: 0.8                    # physical parameter of config/systems/three_channel.yaml
    d23: -0.5                   # physical parameter of config/systems/three_channel.yaml
    # Inputs: one signal spec per input; '' = the description's rich multisines.
    inputs:
      g1: ''
      g2: ''
      g3: ''

/**/identifier_node:
  ros__parameters:
    model: three_channel        # the generated model (read-only)
    signal_map:                 # model signal: JointState name carrying it
      g1: 'g1'
      g2: 'g2'
      g3: 'g3'
      y1_1: 'y1_1'
      y2_1: 'y2_1'
      y3_1: 'y3_1'
      y1_2: 'y1_2'
      y2_2: 'y2_2'
      y3_2: 'y3_2'
