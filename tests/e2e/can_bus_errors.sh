#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: a fast run on vcan0 (bus timing classic) with a bus_error
# fault failing every DEPTH frame (10 Hz) with a CRC error for 150 ms from 2 s. can.log holds the error
# frames as candump -e writes them (CAN_ERR_PROT | BUSERROR | CNT, the CRC location, the
# node's TEC: 8, 16, ...); after 16 the node is error-passive, after 32 bus-off (events and a
# CAN_ERR_BUSOFF line); while bus-off DEPTH sends nothing; it is back (CAN_ERR_RESTARTED) no
# sooner than 128 x 11 bit times later; after the fault its frames flow again; the summary has
# the node's counters. The same scenario with can.bus_timing ideal is refused, saying why.
# Usage: can_bus_errors.sh LAUV_HIL CONFIG
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2

dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat >"$dir/errors.yaml" <<'YAML'
name: depth-crc-errors
description: every DEPTH frame fails its CRC for 150 ms
faults:
  - name: depth-crc
    kind: bus_error
    target: {device: depth}
    params: {type: crc}
    trigger: {at_s: 2}
    duration_s: 0.15
YAML
"$lauv_hil" run --config "$config" --can vcan0 --fast --duration 4 --quiet --control none --log-dir "$dir/run" \
  --scenario "$dir/errors.yaml" --pcap "$dir/run.pcapng" >"$dir/bridge.out" 2>&1 || fail "bridge: $(<"$dir/bridge.out")"
python3 - "$dir/run/can.log" "$dir/run/events.jsonl" "$dir/run/summary.json" <<'PY'
import json, sys
epoch = 1700000000.0
lines = []
for l in open(sys.argv[1]):
    stamp, iface, frame = l.split()[:3]
    ident, data = frame.split("#")
    lines.append((float(stamp.strip("()")) - epoch, int(ident, 16), data))
prot = [(t, d) for t, i, d in lines if i == 0x20000288]  # CAN_ERR_FLAG | PROT | BUSERROR | CNT
assert prot, "no bus error frames in can.log"
assert all(d[6:8] == "08" for _, d in prot), "not CRC-sequence errors"
assert 2.0 <= prot[0][0] < 2.16, f"first error at {prot[0][0]}"
tecs = [int(d[12:14], 16) for _, d in prot[:32]]
assert tecs == [8 * k for k in range(1, 32)] + [255], f"TEC of the first 32 errors: {tecs}"
events = [json.loads(l) for l in open(sys.argv[2])]
node_events = [e for e in events if e["event"].startswith("can_") and e["device"] == "DEPTH"]
kinds = [e["event"] for e in node_events[:3]]
assert kinds == ["can_error_passive", "can_bus_off", "can_error_active"], kinds
# Every other node received the error flags: REC up by one each, down by one per good frame.
receivers = {e["device"] for e in events if e["event"] == "can_error_passive" and e["device"] != "DEPTH"}
t_passive, t_off, t_back = (e["t_sim"] for e in node_events[:3])
assert abs(t_passive - prot[15][0]) < 2e-6 and abs(t_off - prot[31][0]) < 2e-6, (t_passive, t_off)
assert t_back - t_off >= 128 * 11 / 500000.0 - 1e-6, f"back {1e3 * (t_back - t_off):.3f} ms after bus-off"
busoff = [t for t, i, d in lines if i == 0x20000240]
restarted = [t for t, i, d in lines if i == 0x20000300]
assert busoff and restarted and abs(busoff[0] - t_off) < 2e-6 and abs(restarted[0] - t_back) < 2e-6, (busoff[:1], restarted[:1])
depth = [t for t, i, d in lines if i in (0x050, 0x704)]
silent = [t for t in depth if t_off < t < t_back]
assert not silent, f"DEPTH frames while bus-off: {silent[:3]}"
assert any(t > 2.16 for t in depth), "no DEPTH frames after the fault"
nodes = {n["node"]: n for n in json.load(open(sys.argv[3]))["bus"]["bus_timing"]["nodes"]}
d = nodes["DEPTH"]
# Back to error-active; its TEC comes down by one per good frame after the fault.
assert d["state"] == "error-active" and d["tec"] < 128 and d["bus_off_count"] >= 1 and d["tx_errors"] >= 32, d
assert nodes["MCU"]["tx_errors"] == 0, nodes["MCU"]
print(f"ok: {len(prot)} error frames; error-passive at {t_passive:.6f} s, bus-off at {t_off:.6f} s, back "
      f"{1e3 * (t_back - t_off):.3f} ms later; DEPTH silent in between; {d['bus_off_count']} bus-offs in the fault; "
      f"receivers error-passive by their REC: {sorted(receivers)}")
PY
pass "CRC errors on DEPTH: error frames, error-passive, bus-off and recovery as ISO 11898-1 counts them"
python3 - "$dir/run.pcapng" <<'PY'
import struct, sys
data = open(sys.argv[1], "rb").read()
pos, errors = 0, 0
while pos + 12 <= len(data):
    kind, length = struct.unpack_from("<II", data, pos)
    if kind == 6:  # an Enhanced Packet Block: the SocketCAN header after 20 bytes
        can_id = struct.unpack_from(">I", data, pos + 28)[0]
        errors += (can_id & 0x20000000) != 0
    pos += length
assert errors > 0, "no error frames in the pcapng"
print(f"ok: {errors} error frames in the pcapng (CAN_ERR_FLAG)")
PY
pass "the pcapng carries the error frames"
if "$lauv_hil" run --config "$config" --can vcan0 --fast --duration 1 --quiet --control none --log-dir "$dir/ideal" \
  --scenario "$dir/errors.yaml" --set can.bus_timing=ideal >"$dir/ideal.out" 2>&1; then
  fail "a bus_error fault was taken with ideal bus timing"
fi
grep -q "bus errors need the bus model, and this run's CAN timing is ideal" "$dir/ideal.out" ||
  fail "the refusal does not say why: $(<"$dir/ideal.out")"
pass "bus_error with ideal timing is refused, saying why"
