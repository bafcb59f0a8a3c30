# A fast campaign on the serial LAUV with no program: the vehicle sits at the surface, a current
# of 0.5 m/s carries it 10 m in 20 s, so "stays put" fails there and passes without it.
# (campaign_cli_test.cpp and slurm_campaign_test.sh: the same jobs here and on Slurm.)
name: drift
bridge: {config: lauv-serial}
pacing: fast
duration_s: 20
axes:
  seeds: [1, 2]
  sweeps:
    current: {key: environment.current_ned_m_s, values: [[0, 0, 0], [0.5, 0, 0]]}
verdicts:
  - name: stays put
    max_abs: {signal: x_m, below: 2}
  - name: no bad requests
    summary: {key: serial.keller.bad_requests, max: 0}
  - name: bridge on time
    timing: {step_lateness_p99_below_s: 0.005}
