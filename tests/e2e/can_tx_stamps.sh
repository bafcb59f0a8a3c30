#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: can.log's ` T` lines carry the stamp the bus gave each
# frame the bridge sent — the kernel's stamp of its copy (CAN_RAW_RECV_OWN_MSGS), the one
# candump's copy carries too — not the time sendmmsg() returned for a whole batch. Every
# frame the bridge sent is in both logs; their stamps are compared frame by frame (each ID's
# k-th frame with candump's k-th of that ID); the differences are printed for the README.
# Usage: can_tx_stamps.sh LAUV_HIL CONFIG
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2

dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
candump -L vcan0 >"$dir/candump.log" &
candump_pid=$!
# candump listens once it logs a marker frame (7FF: no message of the DBC, outside the bridge's filter).
candump_ready() { cansend vcan0 7FF#01 && grep -q '7FF#01' "$dir/candump.log"; }
wait_for 10 candump_ready || fail "candump did not start"
"$lauv_hil" run --config "$config" --can vcan0 --realtime --duration 5 --quiet --control none --log-dir "$dir/run" \
  >"$dir/bridge.out" 2>&1 || fail "bridge: $(<"$dir/bridge.out")"
has_all() { [[ $(wc -l <"$dir/candump.log") -ge $(grep -c ' T$' "$dir/run/can.log") ]]; }
wait_for 10 has_all || fail "candump has fewer frames than the bridge sent"
kill "$candump_pid"
wait "$candump_pid" 2>/dev/null || true

python3 - "$dir/run/can.log" "$dir/candump.log" "$dir/run/summary.json" <<'PY'
import collections, json, sys
def frames(path, want_t):
    by_id = collections.defaultdict(list)
    for line in open(path):
        parts = line.split()
        if len(parts) < 3 or (want_t and (len(parts) < 4 or parts[3] != "T")):
            continue
        by_id[parts[2]].append(float(parts[0].strip("()")))
    return by_id
ours, bus = frames(sys.argv[1], True), frames(sys.argv[2], False)
diffs = []
for frame, stamps in ours.items():
    theirs = bus.get(frame, [])
    if len(theirs) < len(stamps):
        sys.exit(f"FAIL: {frame}: {len(stamps)} sent, candump saw {len(theirs)}")
    # The same data may repeat: pair each ID#DATA's k-th occurrence with candump's k-th.
    diffs += [(a - b) * 1e6 for a, b in zip(stamps, theirs)]
diffs.sort()
n = len(diffs)
if n < 100:
    sys.exit(f"FAIL: only {n} frames sent")
summary = json.load(open(sys.argv[3]))["bus"]
exact = sum(1 for d in diffs if abs(d) < 0.5)
print(f"ok: {n} sent frames, can.log - candump stamp: exact {exact}, median {diffs[n // 2]:+.0f} us, "
      f"p1 {diffs[n // 100]:+.0f} us, p99 {diffs[n * 99 // 100]:+.0f} us, min {diffs[0]:+.0f} us, max {diffs[-1]:+.0f} us; "
      f"stamped by the bus {summary['tx_stamped_by_bus']}, at send {summary['tx_stamped_at_send']}")
if exact < n * 0.99:
    sys.exit(f"FAIL: only {exact} of {n} T stamps equal candump's")
PY
