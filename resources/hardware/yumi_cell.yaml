# Capstan hardware cell: ABB YuMi (IRB 14000) over EGM, two ATI Mini20 on
# Net F/T boxes. Every field is required; a missing, unknown or out-of-range
# field is an error naming it. Addresses are IPv4; the defaults below are
# ABB's service port network and ATI's factory address, change them to
# your cell's. First run: build/bin/capstan-run hw-check --hw-config THIS_FILE
control_rate_hz: 250              # EGM cycle of the controller (EGMActJoint \SampleRate:=4)
local_address: 0.0.0.0            # where this PC binds its UDP sockets
calibration: yumi_calibration.yaml  # wrist calibration, relative to this file
ft_alignment: mean                # mean: mean of the records since the last tick; latest: the last record
bias_on_start: false              # send Net F/T "set software bias" when connecting (nothing held!)
watchdog:
  egm_missed_cycles: 3            # no EgmRobot for this many cycles -> fault, arms held
  ft_timeout_ms: 20               # no RDT record for this long -> fault, arms held
limits:
  velocity_scale: 0.5             # fraction of the URDF joint velocity limits
  max_tracking_error_deg: 2.0     # the joint reference never leads the measured joint by more
  max_tension_N: 6.0              # a primitive stops above this cable force
  workspace_min_m: [0.15, -0.45, 0.0]   # TCP box in the base frame [m]
  workspace_max_m: [0.70, 0.45, 0.45]
  max_tcp_speed_m_s: 0.05
  max_tcp_rate_rad_s: 0.5
arms:
  right:
    controller_address: 192.168.125.1   # the IRC5's address; packets from anyone else are dropped
    egm_port: 6512                # UCdevice of the right arm's EGM (ROB_R)
    sensor_address: 192.168.1.1   # Net F/T box of the right wrist
    sensor_port: 49152            # RDT port
    sensor_local_port: 0          # 0: any free port
    counts_per_force: 1000000     # from the box's web page (Mini20: 1e6 counts per N)
    counts_per_torque: 1000000    # counts per N m
    force_limit_N: 20             # raw force above this -> fault
    torque_limit_Nm: 0.5
  left:
    controller_address: 192.168.125.1
    egm_port: 6511                # ROB_L
    sensor_address: 192.168.1.2
    sensor_port: 49152
    sensor_local_port: 0
    counts_per_force: 1000000
    counts_per_torque: 1000000
    force_limit_N: 20
    torque_limit_Nm: 0.5
cable:                            # the DLO held between the grippers
  length_between_grippers_m: 0.30
  mass_per_length_kg_per_m: 0.02    # nominal, from the data sheet
  diameter_m: 0.006
  bending_stiffness_Nm2: 2.0e-5     # EI from the data sheet (0: the paper's straight spans)
  axial_stiffness_N: 0            # EA; 0: inextensible
  friction_mu: 0.1
  hanging_right_m: 0.0            # free DLO beyond each grasp
  hanging_left_m: 0.0
