#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: an error-frame storm (a bench bus flapping between
# error-passive, bus-off and restarted thousands of times a second) costs bounded work: every
# error frame is counted, the can_state events are rate-limited like the twins' (the rest
# counted in events_suppressed), the BUS-OFF warning reaches stderr at most about once a second.
# Usage: can_error_storm.sh LAUV_HIL CONFIG
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2

dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
start_bridge "$lauv_hil" "$config" "$dir"
answers() { "$lauv_hil" ctl --socket "$dir/control.sock" --json status >/dev/null 2>&1; }
wait_for 60 answers || fail "the daemon does not answer: $(<"$dir/bridge.err")"

# 15000 error frames at about 5000 a second (as a flapping bench bus): passive, bus-off, restarted.
frames=15000
python3 - "$frames" <<'PY'
import socket, struct, sys, time
s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
s.bind(("vcan0",))
kinds = [(0x20000004, bytes([0, 0x20, 0, 0, 0, 0, 0, 0])), (0x20000040, bytes(8)), (0x20000100, bytes(8))]
sent = 0
while sent < int(sys.argv[1]):
    can_id, data = kinds[sent % 3]
    try:
        s.send(struct.pack("=IB3x8s", can_id, 8, data))
        sent += 1
        if sent % 50 == 0:
            time.sleep(0.01)
    except OSError:  # ENOBUFS: the queue is full for a moment
        pass
PY
# Taken or dropped by the kernel (a full receive queue, SO_RXQ_OVFL): every one accounted for.
accounted() { "$lauv_hil" ctl --socket "$dir/control.sock" --json links | jq '.result.links[] | select(.name == "can") | .error_frames + .rx_kernel_overflow'; }
all_taken() { [[ $(accounted) == "$frames" ]]; }
wait_for 120 all_taken || fail "error frames taken or dropped: $(accounted) of $frames"
kill -TERM "$bridge"
status=0
wait "$bridge" || status=$?
expect_eq "bridge exit status" 0 "$status"

expect_eq "every error frame counted" "$frames" "$(jq '.bus.error_frames + .bus.rx_kernel_overflow' "$dir/run/summary.json")"
taken=$(jq '.bus.error_frames' "$dir/run/summary.json")
wall_s=$(jq '.t_sim_s | ceil' "$dir/run/summary.json")
events=$(grep -c '"event":"can_state"' "$dir/run/events.jsonl" || true)
((events <= 50 * (wall_s + 1))) || fail "can_state events: $events in ${wall_s} s (at most 50 a second)"
pass "can_state events rate-limited: $events in ${wall_s} s"
suppressed=$(jq '.events_suppressed' "$dir/run/summary.json")
((events + suppressed >= taken / 2)) || fail "can_state events $events + suppressed $suppressed for $taken error frames"
pass "every change an event or counted: $events + $suppressed"
warnings=$(grep -c 'BUS-OFF' "$dir/bridge.err" || true)
((warnings <= wall_s + 1)) || fail "BUS-OFF warnings on stderr: $warnings in ${wall_s} s"
pass "BUS-OFF warnings on stderr: $warnings in ${wall_s} s"
