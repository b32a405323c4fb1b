# ROS 2 parameter file for Example 1, the two-channel tracking system (eqs 31-34), usable
# as --params-file for BOTH nodes:
#   plant_node      --ros-args --params-file config/tracking.yaml
#   identifier_node --ros-args --params-file config/tracking.yaml
# (on a ROS machine: ros2 run tcs_identifier <node> --ros-args --params-file ...).
# Every parameter is described in docs/nodes.md.  ROS parameters are typed: a double must be
# written with a decimal point (100.0, not 100).  Parameters marked read-only can only be
# set at start; the others can be changed while the node runs (ros2 param set ...).
/**/plant_node:
  ros__parameters:
    system: tracking            # tracking | corrector | layered (read-only)
    rate: 100.0                 # samples per second [Hz], 0.1 .. 1000 (read-only)
    time_scale: 1.0             # simulated s per wall-clock s: 1.0 = real time, 20.0 = 20x faster
    start_time: 0.0             # stamp of sample 0 [s]; -1.0 = the system clock at start (read-only)
    duration: 0.0               # stop and exit after this many simulated s; 0.0 = run until stopped
    noise_std: 0.0              # std of the Gaussian noise added to every published signal
    seed: 0                     # seed of that noise; -1 = a different stream every run
    max_step: 0.001             # largest RK4 substep of the simulation [s]
    publish_clock: false        # also publish /clock with the newest sample stamp (read-only)
    wait_for_subscribers: 0     # start once this many subscribers are on signals (read-only)
    # True plant parameters: the paper's values (changing one restarts the plant from rest).
    a_x: 1.2                    # pole of the x channels, eqs (31), (33)
    b_x: 2.0                    # gain of the x channels
    a_y: 5.95                   # damping of the y channels, eqs (32), (34)
    b_y: 1.0                    # gain of the y channels
    k: 5.0                      # derivative gain of the cross-connections
    # Inputs: one signal spec per input, a YAML/JSON mapping in a string
    # (docs/signals_and_plants.md).  Two or more frequencies per input, and g1 unlike g, make
    # all parameters identifiable; the paper's single sinusoid (empty string: '') leaves
    # model (36.2) unidentifiable.
    inputs:
      g: '{type: multisine, components: [{amplitude: 1.0, omega: 0.2}, {amplitude: 1.0, omega: 0.9}, {amplitude: 1.0, omega: 5.0}]}'
      g1: '{type: multisine, components: [{amplitude: 1.0, omega: 7.0}, {amplitude: 1.0, omega: 7.7}]}'

/**/identifier_node:
  ros__parameters:
    model: tracking             # shipped model name or path of a model file (read-only)
    qos:
      profile: reliable         # reliable | sensor_data (BEST_EFFORT) for signals (read-only)
      depth: 1000               # queue depth of the signals subscription (read-only)
    executor: events            # events (EventsExecutor, faster) | single (read-only)
    diagnostics_period: 1.0     # /diagnostics period [s of wall-clock time] (read-only)
    publish_every: 1            # publish outputs after every Nth processed sample
    loop_threshold: 1.0         # a stamp this far [s] back = the stream restarted: reset
    gap_factor: 10.0            # a step over this many nominal periods is a gap: filters restart
    signal_map:                 # model signal: JointState name carrying it; quote names ('y' unquoted is a bool)
      g: 'g'
      g1: 'g1'
      x: 'x'
      y: 'y'
      y1: 'y1'
    # Gains and filter constants: by default the model file's (config/models/tracking.yaml).
    # To override some, uncomment and edit these lines (the values shown are examples); they
    # can also be changed while the node runs (ros2 param set).  Invalid values are rejected.
    # chi:                      # observer gain chi per equation (quote the keys)
    #   '36.1': 1.5
    #   '36.2': 2.0
    # gamma:                    # adaptation gain gamma per model parameter (> 0)
    #   ahat_x: 3.0
    #   ahat_upsilon: 3.0
    # (the law itself is the parameter law: -p law:=rls; docs/laws.md)
    # law:
    #   gain_scaling: power     # power: gains normalised by regressor power; none: fixed
    #   power_window: 20.0      # window of that regressor power [s]
    #   warmup: 20.0            # estimates held for this long after the first sample [s]
    # constants:
    #   mu1: 1.5                # filter pole of (35); changing it restarts the estimates
