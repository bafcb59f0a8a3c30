#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: a fast run on vcan0 with the default can.bus_timing (auto:
# classic on a virtual interface), the twins' timers without jitter. In its can.log no two
# frames overlap on the wire (each
# frame's EOF stamp is at least its own bit time after the one before), the six heartbeats
# released together at 1 s leave back to back in ID order, every ID's measured worst response
# stays within `lauv-hil bus-analysis`'s bound (and `lauv-hil jitter RUN` shows it so), and the
# choice is in the summary; with the AHRS
# as a FIFO node its heartbeat holds back its data; an unknown can.fifo_nodes entry is a config
# error naming the DBC's nodes.
# Usage: can_bus_timing.sh LAUV_HIL CONFIG FRAME_BITS_SUM
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2 frame_bits_sum=$3

dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# No timer jitter: the nodes' frames due together are released together (at 1 s: every heartbeat).
no_jitter=()
for device in motor_controller servo_controller ahrs depth_sensor lbl_modem gps; do
  no_jitter+=(--set "can.devices.$device.timer_jitter_s=0")
done
"$lauv_hil" run --config "$config" --can vcan0 --fast --duration 20 --control none --log-dir "$dir/run" "${no_jitter[@]}" \
  >"$dir/bridge.out" 2>&1 || fail "bridge: $(<"$dir/bridge.out")"
grep -q "vcan0: bus timing classic at 500000 bit/s (vcan0 is a virtual interface" "$dir/bridge.out" ||
  fail "the start does not say the bus timing: $(<"$dir/bridge.out")"
"$frame_bits_sum" --each "$dir/run/can.log" >"$dir/bits.txt"
"$lauv_hil" bus-analysis --json --jitter-ms 0.4 >"$dir/bounds.json"
python3 - "$dir/bits.txt" "$dir/run/summary.json" "$dir/bounds.json" "$dir/run/timing.json" <<'PY'
import json, sys
rows = [l.split() for l in open(sys.argv[1])]
sent = [(float(t), int(i, 16), int(b)) for t, i, b, d in rows if d == 'T']
assert len(sent) > 3000, f"only {len(sent)} frames sent"
rate, slack = 500000.0, 1.5e-6  # candump stamps have microseconds
for (t0, _, _), (t1, i1, b1) in zip(sent, sent[1:]):
    assert t1 - t0 >= b1 / rate - slack, f"0x{i1:03X} at {t1:.6f}: {1e6*(t1-t0):.1f} us after the frame before, needs {1e6*b1/rate:.1f}"
print(f"ok: {len(sent)} frames, none overlapping on the wire")
beats = [(t, i, b) for t, i, b in sent if 0x701 <= i <= 0x706 and 1.0 <= t - 1700000000.0 < 1.02]
assert [i for _, i, _ in beats] == list(range(0x701, 0x707)), f"heartbeats at 1 s: {[hex(i) for _, i, _ in beats]}"
for (t0, _, _), (t1, _, b1) in zip(beats, beats[1:]):
    assert abs((t1 - t0) - b1 / rate) < slack, "heartbeats not back to back"
print("ok: the heartbeats released together left in ID order, back to back")
timing = json.load(open(sys.argv[2]))["bus"]["bus_timing"]
assert timing["mode"] == "classic", timing
timing_file = json.load(open(sys.argv[4]))
assert timing_file["counters"]["can_bus_timing"]["ids"] == timing["ids"], "timing.json and summary.json differ"
bounds = {m["id"]: m for m in json.load(open(sys.argv[3]))["messages"]}
checked = 0
for key, measured in timing["ids"].items():
    b = bounds.get(int(key, 16))
    if b is None:
        continue
    assert measured["response_max_s"] <= b["response_s"], f"{b['name']}: {measured['response_max_s']} s > bound {b['response_s']} s"
    checked += 1
assert checked >= 14, f"only {checked} periodic IDs measured"
print(f"ok: {checked} periodic IDs within their analytic bounds; bus load {100*timing['load']:.1f} %")
PY
# The same run as `lauv-hil jitter` shows it: each ID's response times beside its bound, none above.
"$lauv_hil" jitter "$dir/run" >"$dir/jitter.txt" || fail "jitter: $(<"$dir/jitter.txt")"
grep -q "CAN bus model (classic, 500000 bit/s)" "$dir/jitter.txt" || fail "no bus model view: $(<"$dir/jitter.txt")"
grep -q "AHRS_Euler" "$dir/jitter.txt" || fail "the view names no message: $(<"$dir/jitter.txt")"
! grep -q "EXCEEDED" "$dir/jitter.txt" || fail "a response time above its bound: $(<"$dir/jitter.txt")"
pass "lauv-hil jitter RUN: every ID's response time beside its analytic bound, none above"
# A FIFO node: the AHRS twin hands its heartbeat to its controller before its data at 2 s;
# lowest ID first its data goes before the heartbeat, first in first out the data waits behind it.
"$lauv_hil" run --config "$config" --can vcan0 --fast --duration 3 --quiet --control none --log-dir "$dir/fifo" \
  "${no_jitter[@]}" --set can.fifo_nodes=AHRS >"$dir/fifo.out" 2>&1 || fail "fifo run: $(<"$dir/fifo.out")"
order_at_2s() { awk '$1 >= "(1700000002.000000)" && $1 < "(1700000002.004000)" { split($3, f, "#"); printf "%s ", f[1] }' "$1"; }
priority=$(order_at_2s "$dir/run/can.log") fifo=$(order_at_2s "$dir/fifo/can.log")
[[ $priority == *"020 021 022 023"*"703"* ]] || fail "lowest ID first: AHRS data not before its heartbeat at 2 s: $priority"
[[ $fifo == *"703 020 021 022 023"* ]] || fail "FIFO AHRS: the heartbeat does not hold its data back at 2 s: $fifo"
pass "a FIFO node's heartbeat holds back its own higher-priority data (priority inversion): $fifo"
if "$lauv_hil" run --config "$config" --can vcan0 --fast --duration 1 --quiet --control none --log-dir "$dir/bad" \
  --set can.fifo_nodes=MCU,NOPE >"$dir/bad.out" 2>&1; then
  fail "an unknown fifo node was accepted"
fi
grep -q "config error: --set can.fifo_nodes=MCU,NOPE: no node 'NOPE' transmits in .*lauv.dbc (its nodes: AHRS, DEPTH, GPS, LBL, MCU, OBC, SCU)" "$dir/bad.out" ||
  fail "the error does not name the nodes: $(<"$dir/bad.out")"
pass "an unknown can.fifo_nodes entry is a config error"
