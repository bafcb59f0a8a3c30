# Two LAUVs in one world (lauv-hil run --world two-lauvs): one ODE world (their hulls can
# touch), one sea, each vehicle on its own CAN bus with its own twins and run folder
# (<run>/alpha/, <run>/bravo/). Each entry is a vehicle config: it extends one of the
# vehicle YAMLs (relative to this file) and overrides what is its own: pose, seed, wiring.
description: two 4-fin LAUVs 200 m apart, alpha on vcan0, bravo on vcan1
environment:                 # shared: applied on top of every vehicle's environment
  seabed_enabled: true
  seabed_depth_m: 40.0
  sound_speed_m_s: 1500.0
  current_ned_m_s: [0.0, 0.0, 0.0]
vehicles:
  - name: alpha
    extends: ../lauv.yaml
    can: {interface: vcan0}
    simulation:
      seed: 1
      initial: {position_ned_m: [0.0, 0.0, 0.0716], heading_deg: 0.0}
  - name: bravo
    extends: ../lauv.yaml
    can: {interface: vcan1}
    simulation:
      seed: 2
      initial: {position_ned_m: [0.0, 200.0, 0.0716], heading_deg: 90.0}
