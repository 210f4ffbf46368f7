# Firmware configuration of one AVS robot (a differential-drive base with a planar
# laser, as in the paper's platform). The typed schema lives in
# onboard/app/robot_config.h; unknown keys are errors. Paths are relative to this file.
robot_id: avs-robot-1

hardware:
  backend: sim                  # real | sim | replay
  sim:
    world_file: ../tools/sim/worlds/three_rooms.yaml
    odometry_noise_fraction: 0.02          # of distance travelled
    odometry_heading_noise_deg_per_m: 1.0
    laser_range_noise_m: 0.01
    seed: 1

link:
  server_address: 127.0.0.1:50051
  heartbeat_period_s: 0.1
  server_timeout_s: 1.0         # server silence before the link is re-established
  reconnect_initial_s: 0.1      # capped exponential backoff ...
  reconnect_max_s: 1.0          # ... at most 1 s between attempts (schema cap: 2 s)
  command_max_age_s: 1.0        # commands stamped older than this are rejected as stale
  telemetry_rate_hz: 20

control:
  rate_hz: 100
  telemetry_rate_hz: 20
  realtime_priority: 50         # SCHED_FIFO where permitted (0: don't ask)
  link_timeout_s: 0.25          # server silent this long -> zero velocity (the path pauses)
  link_abort_s: 2.0             # ... this long -> the path is aborted
  laser_timeout_s: 0.5          # laser older than this -> stop
  lookahead_m: 0.5
  goal_tolerance_m: 0.15

base:
  wheel_radius_m: 0.1
  track_width_m: 0.45
  robot_radius_m: 0.25          # Pioneer 3-DX-like body; passes 0.9 m doors with the margin below
  max_linear_mps: 0.5
  max_angular_radps: 1.0
  max_linear_accel_mps2: 0.8
  max_angular_accel_radps2: 3.0
  safety_margin_m: 0.1          # the laser never lets anything closer than this to the body

# The drives' CAN bus. On the robot: socketcan (e.g. can0). In simulation:
# in_process (the simulated drives run inside avs-onboard, stepped by its
# control loop) or udp (cannelloni frames to avs-sim-drives in another process).
can:
  transport: in_process
  in_process: {rx_capacity: 256}   # frames buffered per sender
  # transport: socketcan
  # socketcan: {interface: can0, max_restarts: 3, restart_delay_s: 0.1}
  # transport: udp
  # udp: {local_address: 127.0.0.1, local_port: 20000, remote_address: 127.0.0.1, remote_port: 20001}

# CANopen CiA 402 drives in velocity mode (DESIGN.md §5). Velocities in wheel rad/s.
drives:
  heartbeat_period_s: 0.1       # our heartbeat (producer, 0x700 + master_node_id)
  heartbeat_timeout_s: 0.3      # a drive silent this long -> quick stop, fault reported
  boot_timeout_s: 5.0
  enable_timeout_s: 2.0
  drive_heartbeat_period_s: 0.1 # the drives' 0x1017
  drive_heartbeat_timeout_s: 0.3 # the drives' 0x1016 consumer time for our heartbeat
  master_node_id: 127
  # A transient communication fault (EMCY 0x8110 CAN overrun, 0x8120 error passive,
  # 0x8130 heartbeat lost, 0x8140 bus-off recovered; or a drive's heartbeat lost here)
  # is reset by the master itself once the cause has been gone for max(heartbeat_timeout_s,
  # drive_heartbeat_timeout_s): e.g. after avs-onboard paused longer than the drives'
  # 0x1016 time. Every other fault (over-current, over-temperature, following error, a
  # reboot, ...) stays latched until a person resets it.
  auto_reset_comm_faults: true
  max_fault_resets_per_min: 3   # per axis in any 60 s (1..60); beyond that it stays latched
  axes:
    - {name: left, node_id: 1, encoder_counts_per_rev: 4096, gear_ratio: 24, max_velocity_radps: 12}
    - {name: right, node_id: 2, encoder_counts_per_rev: 4096, gear_ratio: 24, invert: true, max_velocity_radps: 12}

# Dynamics of the simulated drives (sim backend with in_process, and avs-sim-drives).
sim_drives: {max_acceleration_radps2: 20, quick_stop_deceleration_radps2: 40, tpdo_period_s: 0.01, boot_delay_s: 0.05}

# Everything the robot publishes and receives, to MCAP (opens in Foxglove; replays
# with --hardware replay:FILE). Written whether or not the server link is up.
recorder:
  enabled: true
  directory: recordings          # relative to avs-onboard's working directory (--record-dir)
  prefix: avs
  max_file_mb: 256               # a new file once the current one passes this
  flush_period_s: 1.0            # a crash loses at most this much

laser:
  mount: [0.15, 0.0, 0.0]       # x, y, yaw in base_link
  height_m: 0.3
