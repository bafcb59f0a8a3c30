#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: random standard and extended data frames (cangen: random
# IDs, lengths 0..8 and data) counted by can-utils' canbusload -e (its exact stuffed-bit count)
# and by can::wire_bits over candump's copy of the same frames: the same number of bits.
# (Data frames only: canbusload counts a remote frame's DLC as data bytes, which a remote
# frame does not carry on the wire.)
# Usage: canbusload_agrees.sh FRAME_BITS_SUM
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
frame_bits_sum=$1

dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
canbusload -e vcan0@500000 >"$dir/load.out" &
load_pid=$!
candump -L vcan0 >"$dir/candump.log" &
candump_pid=$!
# canbusload has its socket once it prints its first (empty) second; candump once it logs a marker.
wait_for 10 grep -q 'vcan0@500000' "$dir/load.out" || fail "canbusload did not start"
candump_ready() { cansend vcan0 7FF#01 && grep -q '7FF#01' "$dir/candump.log"; }
wait_for 10 candump_ready || fail "candump did not start"
cangen vcan0 -g 0.5 -n 1500 -I r -L r -D r
cangen vcan0 -g 0.5 -n 500 -e -I r -L r -D r
all_logged() { [[ $(wc -l <"$dir/candump.log") -ge 2001 ]]; }
wait_for 10 all_logged || fail "candump logged $(wc -l <"$dir/candump.log") of at least 2001 frames"
# canbusload prints each second after it ended: wait until its lines hold every frame logged.
logged=$(wc -l <"$dir/candump.log")
load_has_all() { [[ $(awk '$1 == "vcan0@500000" { f += $2 } END { print f + 0 }' "$dir/load.out") -ge $logged ]]; }
wait_for 10 load_has_all || fail "canbusload counted fewer frames than candump logged ($logged)"
kill "$load_pid" "$candump_pid"
wait 2>/dev/null || true

read -r frames bits < <("$frame_bits_sum" "$dir/candump.log")
read -r load_frames load_bits < <(awk '$1 == "vcan0@500000" { f += $2; b += $3 } END { print f, b }' "$dir/load.out")
echo "candump: $frames frames, $bits bits by can::wire_bits; canbusload -e: $load_frames frames, $load_bits bits"
expect_eq "frames counted" "$frames" "$load_frames"
expect_eq "bits on the wire" "$bits" "$load_bits"
