# ROS 2 parameter file for Example 2, the pseudo-linear two-channel corrector (eq 38), usable
# as --params-file for BOTH nodes:
#   plant_node      --ros-args --params-file config/corrector.yaml
#   identifier_node --ros-args --params-file config/corrector.yaml
# (on a ROS machine: ros2 run tcs_identifier <node> --ros-args --params-file ...).
# Every parameter is described in docs/nodes.md.  ROS parameters are typed: a double must be
# written with a decimal point (100.0, not 100).  Parameters marked read-only can only be
# set at start; the others can be changed while the node runs (ros2 param set ...).
# The corrector converges slowly (hundreds of simulated seconds): use time_scale > 1.
/**/plant_node:
  ros__parameters:
    system: corrector           # tracking | corrector | layered (read-only)
    rate: 100.0                 # samples per second [Hz], 0.1 .. 1000 (read-only)
    time_scale: 1.0             # simulated s per wall-clock s: 1.0 = real time, 20.0 = 20x faster
    start_time: 0.0             # stamp of sample 0 [s]; -1.0 = the system clock at start (read-only)
    duration: 0.0               # stop and exit after this many simulated s; 0.0 = run until stopped
    noise_std: 0.0              # std of the Gaussian noise added to every published signal
    seed: 0                     # seed of that noise; -1 = a different stream every run
    max_step: 0.001             # largest RK4 substep of the simulation [s]
    publish_clock: false        # also publish /clock with the newest sample stamp (read-only)
    wait_for_subscribers: 0     # start once this many subscribers are on signals (read-only)
    # True plant parameters: the paper's values; mu2 is not in the paper (2.7 reproduces its
    # x1-x2 correlation of 0.94).  Changing one restarts the plant from rest.
    alpha1: 1.05                # pole of the x1 channel
    beta1: 3.5                  # gain of the x1 channel
    alpha2: 2.2                 # pole of the x2 channel
    mu2: 2.7                    # derivative gain of the x2 channel
    beta2: 2.2                  # gain of the x2 channel
    alpha01: 3.0                # damping of the plant x6
    alpha02: 5.03               # stiffness of the plant x6
    beta0: 5.2                  # gain of the plant x6
    # Input g: a signal spec as a YAML/JSON mapping in a string (docs/signals_and_plants.md);
    # empty string '' = the paper's g = sin(0.05 pi t), which converges far more slowly.
    inputs:
      g: '{type: multisine, components: [{amplitude: 1.0, omega: 0.3}, {amplitude: 0.6, omega: 1.1}, {amplitude: 0.4, omega: 2.9}]}'

/**/identifier_node:
  ros__parameters:
    model: corrector            # shipped model name or path of a model file (read-only)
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
      x1: 'x1'
      x2: 'x2'
      x6: 'x6'
    # Gains and filter constants: by default the model file's (config/models/corrector.yaml).
    # To override some, uncomment and edit these lines (the values shown are examples); they
    # can also be changed while the node runs (ros2 param set).  Invalid values are rejected.
    # chi:                      # observer gain chi per equation: k1, k2, k6 (quote the keys)
    #   '39': 2.0
    #   '40': 2.0
    #   '41': 2.0
    # gamma:                    # adaptation gain gamma per model parameter (> 0)
    #   alphahat_1: 3.0
    #   alphahat_pu: 3.0
    # (the law itself is the parameter law: -p law:=rls; docs/laws.md)
    # law:
    #   gain_scaling: power     # power: gains normalised by regressor power; none: fixed
    #   power_window: 20.0      # window of that regressor power [s]
    #   warmup: 20.0            # estimates held for this long after the first sample [s]
    # constants:
    #   lam: 1.0                # filter pole of the filtered (40); changes restart estimates
    #   mu6: 3.0                # filter pole of (41); changes restart the estimates
