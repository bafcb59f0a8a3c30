#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: `lauv-hil replay` while the interface refuses sends with
# ENOBUFS (an LD_PRELOAD of sendmmsg, tests/support/sendmmsg_enobufs_preload.cpp). Recorded
# frames that wait in the link's retry queue count as replayed only when they reach the bus:
#  - without refusals every recorded MCU frame goes (replayed_frames = frames_per_pass);
#  - refused from the 5th call to the end, the retry queue fills (256) and what waits in it
#    at the stop is never sent: replayed_frames is exactly the MCU frames in can.log, and
#    replayed + not_sent + waiting = the recorded frames.
# Usage: replay_enobufs.sh LAUV_HIL CONFIG PRELOAD_LIBRARY
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2 preload=$3

dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$lauv_hil" run --config "$config" --can vcan0 --fast --duration 8 --quiet --control none --log-dir "$dir/recorded" \
  >"$dir/recorded.out" 2>&1 || fail "recording run: $(<"$dir/recorded.out")"

replay() {  # replay NAME [ENOBUFS WINDOWS]: the whole 8-s log and 2 s more, in real time
  LD_PRELOAD=${2:+$preload} LAUV_TEST_SENDMMSG_ENOBUFS=${2:-} "$lauv_hil" replay "$dir/recorded/can.log" --nodes MCU \
    --config "$config" --can vcan0 --duration 10 --quiet --control none --log-dir "$dir/$1" >"$dir/$1.out" 2>&1 ||
    fail "replay $1: $(<"$dir/$1.out")"
}
field() { jq -r ".. | objects | select(has(\"replayed_frames\")) | $2" "$dir/$1/summary.json"; }
# MCU_ThrusterStatus (0x030) and MCU_Heartbeat (0x701) sent by the bridge: the replayed ones (no MCU twin).
mcu_frames_sent() { grep -cE ' vcan0 (030|701)#[0-9A-F]* T$' "$dir/$1/can.log" || true; }

replay plain
recorded=$(field plain .frames_per_pass)
((recorded >= 70)) || fail "only $recorded MCU frames recorded in 8 s (10 Hz expected)"
expect_eq "plain: replayed, not sent, waiting" "$recorded 0 0" "$(field plain '"\(.replayed_frames) \(.not_sent) \(.waiting)"')"
expect_eq "plain: MCU frames in can.log" "$recorded" "$(mcu_frames_sent plain)"

replay refused "5-100000000"
read -r replayed not_sent waiting < <(field refused '"\(.replayed_frames) \(.not_sent) \(.waiting)"')
((not_sent > 0)) || fail "refused: no recorded frame was lost (replayed $replayed, waiting $waiting)"
expect_eq "refused: replayed_frames = MCU frames in can.log" "$(mcu_frames_sent refused)" "$replayed"
expect_eq "refused: replayed + not_sent + waiting = recorded" "$recorded" "$((replayed + not_sent + waiting))"
overflow=$(jq -r '.. | objects | select(has("tx_retry_overflow")) | .tx_retry_overflow' "$dir/refused/summary.json" | head -1)
((overflow > 0)) || fail "refused: the retry queue never overflowed"
pass "refused: $replayed replayed, $not_sent not sent, $waiting waiting, $overflow beyond the retry queue's bound"
