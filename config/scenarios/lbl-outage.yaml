# Acoustic navigation trouble: multipath outliers (a range 15 m long, one reply in ten) from
# the start of the first command, then the LBL modem goes silent for 30 s.
name: lbl-outage
description: LBL multipath outliers, then 30 s without any LBL frame
faults:
  - name: lbl-multipath
    kind: signal
    target: {message: LBL_Range}
    params: {signal: TravelTime, offset: 0.02, probability: 0.1}
    trigger: {after: first_command}
  - name: lbl-outage
    kind: silence
    target: {device: lbl_modem}
    trigger: {at_s: 40}
    duration_s: 30
