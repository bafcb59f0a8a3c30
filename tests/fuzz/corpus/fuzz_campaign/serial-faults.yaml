# The serial closed loop (lauv-onboard-serial, the real LAUV's serial devices on ptys) across the
# shipped fault scenarios that apply to the serial devices and four seeds: 16 real-time jobs of
# 80 s, two at once on two cores (about 11 min). The nominal jobs pass; so do the fin jam (the
# other three fins hold depth and heading) and the thruster's degradation (30 s of lost thrust
# still within the depth tolerance); the silent Keller fails: the on-board software gives up
# on its depth sensor and stops the mission ("the program exited with status 4").
# (depth-sensor-failure.yaml is the CAN depth sensor's: with lauv-serial its jobs would be
# invalid, "this run has no device 'depth_sensor'".)
#   lauv-hil campaign plan serial-faults     # the 16 jobs and their ids
#   lauv-hil campaign run serial-faults      # runs them, writes campaigns/serial-faults/report.html
name: serial-faults
bridge:
  config: lauv-serial
pacing: realtime
duration_s: 80
axes:
  scenarios: [none, fin-jam, thruster-degradation, keller-silent]
  seeds: {from: 1, to: 4}
program:
  command: [lauv-onboard-serial, --tty-dir, "{tty_dir}", --depth, "3", --heading, "60", --speed, "1.2", --duration, "70"]
verdicts:
  - name: program exits 0
    program_exit: 0
  - name: holds depth
    max_abs_error: {signal: depth_m, target: 3.0, window_s: [50, 70], below: 0.3}
  - name: holds heading
    max_abs_error: {signal: heading_deg, target: 60, window_s: [50, 70], below: 5}
  - name: roll bounded
    max_abs: {signal: roll_deg, below: 30}
  - name: no bad requests at the AHRS
    summary: {key: serial.ahrs.bad_requests, max: 0}
  - name: gives up on a silent Keller within 5 s
    event: {event: port_closed, device: keller, after_fault: keller-silent, within_s: 5}
  - name: bridge on time
    timing: {step_lateness_p99_below_s: 0.005}
