#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: `lauv-hil run --pcap` as a Wireshark user reads it.
# A real-time run on vcan0 while cansend puts 6 frames on the bus (one remote), stopped by
# SIGTERM: tshark reads the capture with every frame of can.log — the same stamps, IDs, data,
# remote flag and direction (epb_flags) in the same order, nothing lost at the stop — and a
# `t_sim=` comment on every packet consistent with the wall clock; `lauv-hil jitter` gives the
# same per-ID statistics and bus load from the capture as from can.log. Then a fast run, where
# every packet's t_sim is its stamp less the fixed epoch (to the microsecond).
# Usage: pcap_readers.sh LAUV_HIL CONFIG DBC
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2 dbc=$3
command -v tshark >/dev/null || fail "tshark not found (package tshark; tools/install-deps)"
command -v jq >/dev/null || fail "jq not found (package jq; tools/install-deps)"

dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT

# tshark's fields of every packet as can.log's lines: "(SECONDS.MICROS) IFACE ID#DATA T|R".
# (Its stamps are printed to the nanosecond; the capture's resolution is microseconds.)
as_can_log() {
  tshark -r "$1" -T fields -E separator=' ' -e frame.time_epoch -e frame.interface_name -e can.id -e can.flags.xtd \
    -e can.flags.rtr -e frame.packet_flags_direction -e data.data 2>"$dir/tshark.err" |
    awk '{
      id = ($4 == "1" || $4 == "True") ? sprintf("%08X", $3) : sprintf("%03X", $3)
      data = ($5 == "1" || $5 == "True") ? "R" : toupper($7)
      dir = ($6 + 0 == 1 || $6 == "0x00000001") ? "R" : "T"
      printf "(%s) %s %s#%s %s\n", substr($1, 1, length($1) - 3), $2, id, data, dir
    }'
}

# --- real time, stopped by SIGTERM ---
"$lauv_hil" run --config "$config" --can vcan0 --realtime --quiet --control none --log-dir "$dir/run" \
  --pcap "$dir/run.pcapng" >"$dir/bridge.out" 2>&1 &
bridge=$!
has_lines() { [[ -s $dir/run/can.log ]]; }
wait_for 60 has_lines || fail "no can.log lines: $(<"$dir/bridge.out")"
# 01E: in the on-board computer's block (the bridge's receive filter), no message of the DBC.
for frame in 01E#01 01E#0203 01E#040506 01E#DEADBEEF 01E#1122334455667788 01E#R; do cansend vcan0 "$frame"; done
# can.log holds a line until the newest stamp is 1 s past it: all six are in once it shows them.
received_all() { (($(grep -c ' R$' "$dir/run/can.log") == 6)); }
wait_for 60 received_all || fail "the bridge did not log the 6 received frames: $(<"$dir/bridge.out")"
kill -TERM "$bridge"
status=0
wait "$bridge" || status=$?
expect_eq "bridge exit status after SIGTERM" 0 "$status"
log=$dir/run/can.log

as_can_log "$dir/run.pcapng" >"$dir/from-pcap.log"
expect_eq "tshark's stderr" "" "$(grep -v 'Running as user' "$dir/tshark.err" || true)"
frames=$(wc -l <"$log")
((frames > 50)) || fail "only $frames frames in can.log"
expect_eq "tshark's packet count = can.log's lines ($frames)" "$frames" "$(wc -l <"$dir/from-pcap.log")"
diff -u "$log" "$dir/from-pcap.log" >"$dir/diff" || fail "tshark's frames differ from can.log: $(head -n 20 "$dir/diff")"
pass "every frame as in can.log: stamp, interface, ID, data, remote flag, direction, order"
expect_eq "the received frames, from the capture" "01E#01 R
01E#0203 R
01E#040506 R
01E#DEADBEEF R
01E#1122334455667788 R
01E#R R" "$(grep ' R$' "$dir/from-pcap.log" | cut -d' ' -f3-)"
expect_eq "summary's pcap packets" "$frames" "$(jq '.pcap.packets' "$dir/run/summary.json")"
expect_eq "summary's pcap interfaces" 1 "$(jq '.pcap.interfaces' "$dir/run/summary.json")"
expect_eq "capture's link type" "SocketCAN" "$(capinfos -E "$dir/run.pcapng" 2>/dev/null | awk -F': *' '/encapsulation/ { print $2 }')"

# Both clocks: every packet has t_sim; in real time the wall stamp less t_sim is the run's
# start, the same for every frame (sent: read together at the send; received: the kernel
# stamp's virtual time) within the clock's resyncs.
tshark -r "$dir/run.pcapng" -T fields -E separator=' ' -e frame.time_epoch -e frame.comment 2>/dev/null >"$dir/clocks"
expect_eq "packets without a t_sim comment" 0 "$(grep -cv ' t_sim=[0-9]*\.[0-9]\{6\}$' "$dir/clocks" || true)"
spread=$(awk '{ sub("t_sim=", "", $2); d = $1 - $2; if (NR == 1 || d < lo) lo = d; if (NR == 1 || d > hi) hi = d }
  END { printf "%.3f", hi - lo }' "$dir/clocks")
awk -v s="$spread" 'BEGIN { exit !(s < 1.0) }' || fail "wall - t_sim spreads over $spread s"
pass "wall - t_sim the same for every packet (spread $spread s)"

# lauv-hil jitter: the same per-ID statistics and bus load from the capture as from can.log.
"$lauv_hil" jitter "$log" --dbc "$dbc" --json | jq -S '{messages, bus_load}' >"$dir/jitter-log.json"
"$lauv_hil" jitter "$dir/run.pcapng" --dbc "$dbc" --json >"$dir/jitter-pcap-full.json"
jq -S '{messages, bus_load}' "$dir/jitter-pcap-full.json" >"$dir/jitter-pcap.json"
expect_eq "jitter's capture format" '"pcapng"' "$(jq '.capture.format' "$dir/jitter-pcap-full.json")"
expect_eq "jitter's frames" "$frames" "$(jq '.capture.frames' "$dir/jitter-pcap-full.json")"
((($(jq '.messages | length' "$dir/jitter-log.json")) >= 15)) || fail "fewer than 15 messages in the jitter report"
diff -u "$dir/jitter-log.json" "$dir/jitter-pcap.json" >"$dir/diff" || fail "jitter differs: $(head -n 20 "$dir/diff")"
pass "jitter: the same periods, gaps, bursts and bus load from the capture as from can.log"
# Wireshark's own writers (editcap): classic pcap at micro- and nanoseconds and its pcapng are
# read with the same statistics (classic pcap names no interface: "if0").
without_names() { jq -S '{messages, bus_load} | del(.messages[].interface, .bus_load[].interface)' "$@"; }
without_names "$dir/jitter-log.json" >"$dir/jitter-log-unnamed.json"
for format in pcap nsecpcap pcapng; do
  editcap -F "$format" "$dir/run.pcapng" "$dir/edited.$format" 2>/dev/null || fail "editcap -F $format"
  "$lauv_hil" jitter "$dir/edited.$format" --dbc "$dbc" --json >"$dir/jitter-edited.json" || fail "jitter on editcap -F $format"
  without_names "$dir/jitter-edited.json" >"$dir/jitter-edited-unnamed.json"
  diff -u "$dir/jitter-log-unnamed.json" "$dir/jitter-edited-unnamed.json" >"$dir/diff" ||
    fail "jitter on editcap -F $format differs: $(head -n 20 "$dir/diff")"
  pass "jitter on editcap -F $format: the same statistics ($(jq -r '.capture.format' "$dir/jitter-edited.json"))"
done

# --- fast mode: every stamp is the fixed epoch + t_sim ---
"$lauv_hil" run --config "$config" --can vcan0 --fast --duration 3 --quiet --control none --log-dir "$dir/fast" \
  --pcap "$dir/fast.pcapng" >"$dir/fast.out" 2>&1 || fail "fast run: $(<"$dir/fast.out")"
as_can_log "$dir/fast.pcapng" >"$dir/fast-from-pcap.log"
diff -u "$dir/fast/can.log" "$dir/fast-from-pcap.log" >"$dir/diff" || fail "fast: tshark's frames differ: $(head -n 20 "$dir/diff")"
pass "fast: $(wc -l <"$dir/fast/can.log") frames as in can.log"
# (can.log's stamp is the epoch + t_sim rounded to the microsecond after the addition, t_sim's
# comment rounded before it: the two may differ by the last microsecond.)
tshark -r "$dir/fast.pcapng" -T fields -E separator=' ' -e frame.time_epoch -e frame.comment 2>/dev/null >"$dir/fast-clocks"
mismatch=$(awk '{
    split($1, t, "."); sub("t_sim=", "", $2); split($2, v, ".")
    stamp_us = (t[1] - 1700000000) * 1000000 + substr(t[2], 1, 6); t_sim_us = v[1] * 1000000 + v[2]
    if (stamp_us - t_sim_us > 1 || t_sim_us - stamp_us > 1) { print NR ": " $0; exit }
  }' "$dir/fast-clocks")
expect_eq "fast: packets whose t_sim is not the stamp - 1700000000 (to 1 us)" "" "$mismatch"
expect_eq "fast: packets" "$(wc -l <"$dir/fast/can.log")" "$(wc -l <"$dir/fast-clocks")"
