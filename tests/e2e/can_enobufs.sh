#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: CAN sends refused with ENOBUFS (the interface's transmit
# queue full). vcan never refuses, so an LD_PRELOAD of sendmmsg (tests/support/
# sendmmsg_enobufs_preload.cpp) fails the calls of its windows. Fast runs are deterministic:
#  - short refusals: every frame still goes, in order (each ID's frames carry the same data in
#    the same order as in a run without refusals), none dropped, tx_retried counts them;
#  - a long one: the retry queue's bound (256) is reached, the rest is dropped, counted in
#    tx_retry_overflow and tx_dropped, and reported (tx_retry_overflow event); can.log still
#    holds exactly the frames that went.
# Usage: can_enobufs.sh LAUV_HIL CONFIG PRELOAD_LIBRARY
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2 preload=$3

dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
run() {  # run NAME DURATION [ENOBUFS WINDOWS]
  LD_PRELOAD=${3:+$preload} LAUV_TEST_SENDMMSG_ENOBUFS=${3:-} "$lauv_hil" run --config "$config" --can vcan0 --fast \
    --duration "$2" --quiet --control none --log-dir "$dir/$1" >"$dir/$1.out" 2>&1 || fail "run $1: $(<"$dir/$1.out")"
}
bus() { jq -r ".bus | $2" "$dir/$1/summary.json"; }
# Each ID's frames in can.log order: "ID#DATA" sorted by ID only (a stable sort keeps the order).
per_id() { awk '{ print $3 }' "$dir/$1/can.log" | sort -s -t'#' -k1,1; }

run plain 200
run refused 200 "5-7,60-64,200-203"
expect_eq "refused: dropped, overflow" "0 0" "$(bus refused '"\(.tx_dropped) \(.tx_retry_overflow)"')"
retried=$(bus refused .tx_retried)
((retried > 0)) || fail "no frame was retried"
pass "refused: $retried frames retried"
expect_eq "refused: frames sent = without refusals" "$(bus plain .tx_frames)" "$(bus refused .tx_frames)"
expect_eq "refused: can.log lines" "$(wc -l <"$dir/plain/can.log")" "$(wc -l <"$dir/refused/can.log")"
cmp -s "$dir/plain/can.log" "$dir/refused/can.log" && fail "the refusals changed no stamp: nothing waited"
per_id plain >"$dir/plain.ids"
per_id refused >"$dir/refused.ids"
diff -q "$dir/plain.ids" "$dir/refused.ids" >/dev/null || fail "each ID's frames differ: $(diff "$dir/plain.ids" "$dir/refused.ids" | head)"
pass "refused: every ID's frames in the same order with the same data"

# 596 refused calls, each retry 1 ms apart: >= 0.6 s of wall time, within the 200-s fast run
# (several seconds) on any machine, so the queue fills, overflows and drains before the end.
run overflow 200 "5-600"
overflow=$(bus overflow .tx_retry_overflow)
((overflow > 0)) || fail "the retry queue never overflowed"
pass "overflow: $overflow frames beyond the retry queue's bound"
expect_eq "overflow: tx_dropped = tx_retry_overflow" "$overflow" "$(bus overflow .tx_dropped)"
((($(bus overflow .tx_retried)) >= 256)) || fail "overflow: fewer than 256 frames retried"
expect_eq "overflow: can.log lines = frames sent" "$(bus overflow .tx_frames)" "$(wc -l <"$dir/overflow/can.log")"
expect_eq "overflow: frames sent + dropped = frames without refusals" "$(bus plain .tx_frames)" \
  "$(($(bus overflow .tx_frames) + overflow))"
# One event for the one long refusal (the queue drained once, after the window).
expect_eq "overflow: tx_retry_overflow events" 1 "$(grep -c '"event":"tx_retry_overflow"' "$dir/overflow/events.jsonl" || true)"
detail=$(jq -r 'select(.event == "tx_retry_overflow") | .detail' "$dir/overflow/events.jsonl")
[[ $detail == "vcan0: 256 frames already wait for the interface's full transmit queue: "*" dropped, and every further one until it drains (tx_retry_overflow counts them)" ]] ||
  fail "overflow event: $detail"
pass "overflow event: $detail"
