# The Keller depth sensor (serial) stops answering at 30 s for 10 s, as a sensor whose cable
# came loose would: the on-board software's depth gets old, and a careful one stops the mission
# (lauv-onboard-serial: "sensor data lost", exit status 4). The CAN depth sensor's version is
# depth-sensor-failure.yaml.
name: keller-silent
description: the Keller depth sensor silent from t = 30 s for 10 s
faults:
  - name: keller-silent
    kind: silence
    target: {device: keller}
    trigger: {at_s: 30}
    duration_s: 10
