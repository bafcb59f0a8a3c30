# Three LAUVs: two on CAN buses (vcan0, vcan1) and one with the real LAUV's serial devices on
# ptys (<runtime dir>/charlie/tty/, see serial.tty_dir in README: point DUNE's serial config there). Their Micro-Modems
# (charlie's, and any vehicle's with devices_on: serial) hear each other: a $CCMPC to another
# vehicle's modem address is answered from the true geometry.
description: two CAN LAUVs and one serial LAUV in one sea
environment:
  seabed_enabled: true
  seabed_depth_m: 40.0
  sound_speed_m_s: 1500.0
vehicles:
  - name: alpha
    extends: ../lauv.yaml
    can: {interface: vcan0}
    simulation: {seed: 1, initial: {position_ned_m: [0.0, 0.0, 0.0716], heading_deg: 0.0}}
  - name: bravo
    extends: ../lauv.yaml
    can: {interface: vcan1}
    simulation: {seed: 2, initial: {position_ned_m: [0.0, 200.0, 0.0716], heading_deg: 90.0}}
  - name: charlie
    extends: ../lauv-serial.yaml
    simulation: {seed: 3, initial: {position_ned_m: [300.0, 100.0, 0.0716], heading_deg: 180.0}}
