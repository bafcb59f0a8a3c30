#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: a whole run on vcan0 with the bus model, counted by
# can-utils' canbusload -e (its exact stuffed-bit count) on the same interface: the model's
# total bits (summary.json bus.bus_timing.bits) equal canbusload's, frame for frame in sum, and
# both equal can::wire_bits over the run's own can.log.
# Usage: can_bus_load_canbusload.sh LAUV_HIL CONFIG FRAME_BITS_SUM
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2 frame_bits_sum=$3

dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
canbusload -e vcan0@500000 >"$dir/load.out" &
load_pid=$!
wait_for 10 grep -q 'vcan0@500000' "$dir/load.out" || fail "canbusload did not start"
# Real time at 4x (5 s of wall time): canbusload's socket keeps up with ~800 frames a second even
# on a loaded machine, where a fast run's bursts could overflow it.
"$lauv_hil" run --config "$config" --can vcan0 --realtime --speedup 4 --duration 20 --quiet --control none \
  --log-dir "$dir/run" >"$dir/bridge.out" 2>&1 || fail "bridge: $(<"$dir/bridge.out")"
sent=$(grep -c ' T$' "$dir/run/can.log")
load_has_all() { [[ $(awk '$1 == "vcan0@500000" { f += $2 } END { print f + 0 }' "$dir/load.out") -ge $sent ]]; }
wait_for 10 load_has_all || fail "canbusload counted fewer frames than the run sent ($sent)"
kill "$load_pid"
wait 2>/dev/null || true
read -r load_frames load_bits < <(awk '$1 == "vcan0@500000" { f += $2; b += $3 } END { print f, b }' "$dir/load.out")
read -r log_frames log_bits < <("$frame_bits_sum" "$dir/run/can.log")
read -r model_frames model_bits < <(python3 -c "
import json, sys
t = json.load(open('$dir/run/summary.json'))['bus']['bus_timing']
print(t['frames'], t['bits'])")
echo "canbusload -e: $load_frames frames $load_bits bits; can.log by can::wire_bits: $log_frames $log_bits; model: $model_frames $model_bits"
expect_eq "frames: canbusload and the model" "$load_frames" "$model_frames"
expect_eq "bits: canbusload and the model" "$load_bits" "$model_bits"
expect_eq "bits: can.log and the model" "$log_bits" "$model_bits"
pass "a whole run's bus bits: the model, canbusload -e and can::wire_bits over can.log agree ($model_bits bits, $model_frames frames)"
