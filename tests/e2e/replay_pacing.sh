#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: `lauv-hil replay --speedup 4` plays an 8-s recording in a
# quarter of the wall time: every recorded MCU frame goes, in order, and the wall-clock span of
# the replayed frames in can.log is the recorded span / 4 (within 10 %: a stretched or unscaled
# replay is 100 % or more off). `--rt` is taken too (SCHED_FIFO where the OS allows it, a
# warning where it does not); `ctl status` shows the replay's progress.
# Usage: replay_pacing.sh LAUV_HIL CONFIG
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2

dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$lauv_hil" run --config "$config" --can vcan0 --fast --duration 8 --quiet --control none --log-dir "$dir/recorded" \
  >"$dir/recorded.out" 2>&1 || fail "recording run: $(<"$dir/recorded.out")"
# 40 s of virtual time: 10 s of wall time, the log's 8 s in the first 2 (then the live twins only).
"$lauv_hil" replay "$dir/recorded/can.log" --nodes MCU --config "$config" --can vcan0 --speedup 4 --rt --duration 40 \
  --quiet --log-dir "$dir/fast" >"$dir/fast.out" 2>&1 &
replay_pid=$!
# `ctl status` while it replays: the replay's part (nodes, pass, frames so far).
status() { "$lauv_hil" ctl --run-dir "$dir/fast" --json status 2>/dev/null; }
replayed_some() { [[ $(status | jq -r '.result.replay.replayed_frames // 0') -gt 0 ]]; }
wait_for 60 replayed_some || fail "ctl status never showed a replayed frame: $(status) $(<"$dir/fast.out")"
expect_eq "ctl status: replay nodes, pass" '["MCU"] 1' "$(status | jq -c -r '"\(.result.replay.nodes) \(.result.replay.pass)"')"
wait "$replay_pid" || fail "replay: $(<"$dir/fast.out")"

# MCU_ThrusterStatus (0x030) and MCU_Heartbeat (0x701): "ID#DATA" in order, and their stamps.
mcu() { grep -E " vcan0 (030|701)#[0-9A-F]*( T)?$" "$dir/$1/can.log" || true; }
mcu recorded | awk '{ print $3 }' >"$dir/recorded.frames"
mcu fast | awk '{ print $3 }' >"$dir/fast.frames"
recorded=$(wc -l <"$dir/recorded.frames")
((recorded >= 70)) || fail "only $recorded MCU frames recorded in 8 s"
expect_eq "replayed_frames" "$recorded" "$(jq -r '.. | objects | select(has("replayed_frames")) | .replayed_frames' "$dir/fast/summary.json")"
cmp -s "$dir/recorded.frames" "$dir/fast.frames" || fail "the replayed MCU frames differ: $(diff "$dir/recorded.frames" "$dir/fast.frames" | head -4)"
pass "the $recorded recorded MCU frames on the bus, in order"

span() { mcu "$1" | sed -E 's/^\(([0-9.]+)\).*/\1/' | awk 'NR == 1 { first = $1 } { last = $1 } END { printf "%.6f", last - first }'; }
recorded_span=$(span recorded) fast_span=$(span fast)
ratio=$(awk -v r="$recorded_span" -v f="$fast_span" 'BEGIN { printf "%.3f", r / f }')
awk -v q="$ratio" 'BEGIN { exit !(q > 3.6 && q < 4.4) }' ||
  fail "recorded span $recorded_span s, replayed over $fast_span s of wall time: x$ratio, not x4"
pass "recorded span $recorded_span s replayed in $fast_span s of wall time (x$ratio)"
