# ROS 2 parameter file for the described system two_layer (config/systems/two_layer.yaml,
# docs/systems.md), usable as --params-file for BOTH nodes:
#   plant_node      --ros-args --params-file config/two_layer.yaml
#   identifier_node --ros-args --params-file config/two_layer.yaml
# The plant is built from the description; the identifier runs its generated model
# (config/models/two_layer.yaml, written by `tcs-model generate two_layer`).
# Every parameter is described in docs/nodes.md; doubles need a decimal point.
/**/plant_node:
  ros__parameters:
    system: two_layer           # a described system (docs/systems.md) (read-only)
    rate: 100.0                 # samples per second [Hz] (read-only)
    time_scale: 1.0             # simulated s per wall-clock s
    duration: 0.0               # stop after this many simulated s; 0.0 = run until stopped
    noise_std: 0.0              # std of the Gaussian noise added to every published signal
    seed: 0                     # seed of that noise; -1 = a different stream every run
    max_step: 0.001             # largest RK4 substep of the simulation [s]
    # True plant parameters: the description's values (a change restarts the plant).
    a1: 1.0                     # physical parameter of config/systems/two_layer.yaml
    b1: 2.0                     # physical parameter of config/systems/two_layer.yaml
    a21: 3.0                    # physical parameter of config/systems/two_layer.yaml
    a22: 2.0                    # physical parameter of config/systems/two_layer.yaml
    b2: 2.5                     # physical parameter of config/systems/two_layer.yaml
    d: 0.5                      # physical parameter of config/systems/two_layer.yaml
    kd: 0.2                     # physical parameter of config/systems/two_layer.yaml
    # Inputs: one signal spec per input; '' = the description's rich multisines.
    inputs:
      g1: ''
      g2: ''

/**/identifier_node:
  ros__parameters:
    model: two_layer            # the generated model (read-only)
    signal_map:                 # model signal: JointState name carrying it
      g1: 'g1'
      g2: 'g2'
      y1_1: 'y1_1'
      y2_1: 'y2_1'
      y1_2: 'y1_2'
      y2_2: 'y2_2'
