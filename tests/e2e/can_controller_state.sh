#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: the bridge follows the CAN controller's state from the
# error frames on its interface. vcan has no controller, so cansend puts the error frames a
# bench's can0 would send on it: error-passive, bus-off, restarted. Each change is a
# can_state event, the status line's link says the state (ctl status), BUS-OFF is warned on
# stderr, and the summary counts error frames and bus-offs.
# Usage: can_controller_state.sh LAUV_HIL CONFIG
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2

dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
start_bridge "$lauv_hil" "$config" "$dir"
link() { "$lauv_hil" ctl --socket "$dir/control.sock" --json status 2>/dev/null | jq -r '.result.link // .link'; }
answers() { [[ $(link) == can* ]]; }
wait_for 60 answers || fail "the daemon does not answer: $(<"$dir/bridge.err")"
expect_eq "link at start" "can up" "$(link)"

state_events() { grep -c '"event":"can_state"' "$dir/run/events.jsonl" || true; }
# CAN_ERR_CRTL (0x004) with data[1] = CAN_ERR_CRTL_TX_PASSIVE (0x20): error-passive.
cansend vcan0 20000004#0020000000000000
passive() { [[ $(link) == "can up ERROR-PASSIVE" ]]; }
wait_for 30 passive || fail "link after the error-passive frame: $(link)"
pass "link after the error-passive frame: can up ERROR-PASSIVE"
# A repeat changes nothing; CAN_ERR_BUSOFF (0x040): bus-off.
cansend vcan0 20000004#0020000000000000
cansend vcan0 20000040#0000000000000000
bus_off() { [[ $(link) == "can up BUS-OFF" ]]; }
wait_for 30 bus_off || fail "link after the bus-off frame: $(link)"
pass "link after the bus-off frame: can up BUS-OFF"
# CAN_ERR_RESTARTED (0x100): the controller is back, error-active.
cansend vcan0 20000100#0000000000000000
active() { [[ $(link) == "can up" ]]; }
wait_for 30 active || fail "link after the restart: $(link)"
pass "link after the restart: can up"
kill -TERM "$bridge"
status=0
wait "$bridge" || status=$?
expect_eq "bridge exit status" 0 "$status"

expect_eq "can_state events" "vcan0: ERROR-ACTIVE -> ERROR-PASSIVE (controller: tx error-passive)
vcan0: ERROR-PASSIVE -> BUS-OFF (bus-off)
vcan0: BUS-OFF -> ERROR-ACTIVE (restarted)" "$(jq -r 'select(.event == "can_state") | .detail' "$dir/run/events.jsonl")"
expect_eq "BUS-OFF warning on stderr" 1 "$(grep -c 'warning: vcan0: ERROR-PASSIVE -> BUS-OFF (bus-off): the bridge' "$dir/bridge.err" || true)"
expect_eq "summary: state, error frames, bus-offs" "ERROR-ACTIVE 4 1" \
  "$(jq -r '.bus | "\(.controller_state) \(.error_frames) \(.bus_off)"' "$dir/run/summary.json")"
expect_eq "summary: error frames are not rx errors" 0 "$(jq '.bus.rx_errors' "$dir/run/summary.json")"
