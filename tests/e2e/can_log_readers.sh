#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: a real-time run of the bridge on vcan0 (at least 4 s, until
# it has received the 5 frames cansend puts on the bus, then SIGINT: a clean stop); the run's can.log (candump -l lines with candump -x's direction
# flag: T sent by the bridge, R received) is in time order and read back by can-utils'
# log2asc and python-can (when installed) with the same frames and directions, and by the
# project's own `lauv-hil jitter` without a bad line.
# Usage: can_log_readers.sh LAUV_HIL CONFIG DBC
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2 dbc=$3
command -v log2asc >/dev/null || fail "log2asc not found (package can-utils; tools/install-deps)"

dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
"$lauv_hil" run --config "$config" --can vcan0 --realtime --quiet --log-dir "$dir/run" >"$dir/bridge.out" 2>&1 &
bridge=$!
# The bridge is up once its own frames reach can.log (the reorder window holds them ~1 s).
has_lines() { [[ -s $dir/run/can.log ]]; }
wait_for 60 has_lines || fail "no can.log lines: $(<"$dir/bridge.out")"
# 01E/01F: in the on-board computer's block (the bridge's receive filter), no message of the DBC.
for data in 01 0203 040506 DEADBEEF 1122334455667788; do cansend vcan0 "01E#$data"; done
cansend vcan0 1F334455#CAFE  # extended: not in the filter, never received
# A loaded machine (UML starts each cansend slowly) must not cut the run short: stop once the
# bridge counted the five frames and ran 4 s of virtual time.
received_all() {
  local s
  s=$("$lauv_hil" ctl --run-dir "$dir/run" status 2>/dev/null) || return 1
  grep -q '"rx_frames": *5[,}]' <<<"$s" || return 1
  local t
  t=$(grep -o '"t_sim_s": *[0-9.eE+-]*' <<<"$s" | head -n 1 | sed 's/.*: *//')
  [[ -n $t ]] && awk -v t="$t" 'BEGIN { exit !(t >= 4.0) }'
}
wait_for 120 received_all || fail "the bridge did not count 5 frames: $("$lauv_hil" ctl --run-dir "$dir/run" status 2>&1)"
kill -INT "$bridge"
status=0
wait "$bridge" || status=$?
expect_eq "bridge exit status" 0 "$status"
log=$dir/run/can.log

# Every line: "(SECONDS.MICROS) vcan0 ID#DATA T|R".
bad=$(grep -cvE '^\([0-9]+\.[0-9]{6}\) vcan0 [0-9A-F]{3}#([0-9A-F]{2})* [TR]$' "$log" || true)
expect_eq "lines not in the can.log format" 0 "$bad"
expect_eq "received frames (R)" "01E#01 R
01E#0203 R
01E#040506 R
01E#DEADBEEF R
01E#1122334455667788 R" "$(grep ' R$' "$log" | cut -d' ' -f3-)"
sent=$(grep -c ' T$' "$log")
((sent > 100)) || fail "only $sent frames sent by the bridge in 4 s"
pass "$sent frames sent (T)"
expect_eq "frames the bridge sent with the R flag" 0 "$(grep ' R$' "$log" | grep -vc ' 01E#' || true)"
# Strictly non-decreasing stamps (awk compares the seconds.micros as numbers of equal width).
order=$(awk '{ t = substr($1, 2, length($1) - 2); if (NR > 1 && t < last) { print NR ": " t " after " last; exit } last = t }' "$log")
expect_eq "lines going back in time" "" "$order"
expect_eq "summary's can_log_out_of_order" '"can_log_out_of_order": 0' "$(grep -o '"can_log_out_of_order": [0-9]*' "$dir/run/summary.json")"
expect_eq "summary's rx_frames" '"rx_frames": 5,' "$(grep -o '"rx_frames": [0-9]*,' "$dir/run/summary.json")"

# can-utils' log2asc: the same frame count, Tx/Rx from the flag.
log2asc -I "$log" vcan0 >"$dir/can.asc"
expect_eq "log2asc frames" "$(wc -l <"$log")" "$(grep -cE '^ +[0-9]+\.[0-9]+ 1 ' "$dir/can.asc")"
expect_eq "log2asc Tx" "$sent" "$(grep -cE ' Tx +d ' "$dir/can.asc")"
expect_eq "log2asc Rx" 5 "$(grep -cE ' Rx +d ' "$dir/can.asc")"
expect_eq "log2asc's 8-byte received frame" 1 "$(grep -cE ' 1E +Rx +d 8 11 22 33 44 55 66 77 88$' "$dir/can.asc")"

# python-can's canutils reader (package python3-can), if there is one.
if /usr/bin/python3 -c 'import can' 2>/dev/null; then
  counts=$(/usr/bin/python3 - "$log" <<'PY'
import sys
import can
messages = list(can.CanutilsLogReader(sys.argv[1]))
rx = [m for m in messages if m.is_rx]
stamps = [m.timestamp for m in messages]
print(len(messages), len(messages) - len(rx), len(rx), stamps == sorted(stamps), rx[-1].data.hex() if rx else "")
PY
)
  expect_eq "python-can: frames, sent, received, in order, last received" "$(wc -l <"$log") $sent 5 True 1122334455667788" "$counts"
else
  echo "skip: python-can not installed (package python3-can)"
fi

# The project's own reader: lauv-hil jitter takes the flagged lines as frames.
report=$("$lauv_hil" jitter "$log" --dbc "$dbc" --json)
expect_eq "jitter bad lines" '"bad_lines": 0' "$(grep -o '"bad_lines": *[0-9]*' <<<"$report" | head -n 1)"
expect_eq "jitter frames" "\"frames\": $(wc -l <"$log")" "$(grep -o '"frames": *[0-9]*' <<<"$report" | head -n 1)"
