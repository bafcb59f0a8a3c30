#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0`: fast runs on vcan0 with the bus model, a babbling node
# flooding ID 0x001 (all-zero data: nearly the worst-case stuffed frame) from 2 s to 4 s.
#   at ~90 % load: the flood's own frames leave in their slots (they win every arbitration),
#     the lowest-priority IDs (the heartbeats) wait far longer than without it, and every frame
#     of every twin still goes (the same count per ID as the run without the flood);
#     `lauv-hil jitter RUN` flags the heartbeats above the DBC-only analytic bound, and
#     `lauv-hil jitter can.log` shows AHRS_Euler's period jitter grown on the on-board side;
#   with four periodic babblers (~88 %) every twin ID within the bound of the analysis told
#     about them (`bus-analysis` on a copy of the DBC with them in it);
#   at the flood's limit (the bus's worst case) with a second babbler, over 100 %: the
#     low-priority nodes are starved, their 32-frame queues overflow (counted), AHRS_Euler
#     barely gets through, and after the flood everything flows again.
# Usage: can_bus_flood_load.sh LAUV_HIL CONFIG FRAME_BITS_SUM
set -euo pipefail
# shellcheck source=../vcan/lib.sh
source "$(dirname "$0")/../vcan/lib.sh"
lauv_hil=$1 config=$2 frame_bits_sum=$3

dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
flood_frame="001#0000000000000000"
echo "(1700000000.000000) vcan0 $flood_frame T" >"$dir/one.log"
bits=$("$frame_bits_sum" --each "$dir/one.log" | awk '{print $3}')
[[ $bits -gt 100 ]] || fail "frame_bits_sum gave '$bits' bits for $flood_frame"
rate90=$(python3 -c "print(int(0.84 * 500000 / $bits))")
scenario() {  # NAME RATE_HZ
  cat >"$dir/$1.yaml" <<YAML
name: $1
description: a babbling node on 0x001 at $2 Hz
faults:
  - name: babble
    kind: flood
    target: {link: can}
    params: {frame: "$flood_frame", rate_hz: $2}
    trigger: {at_s: 2}
    duration_s: 2
YAML
}
run() {  # FOLDER [ARGS...]
  local folder=$1
  shift
  "$lauv_hil" run --config "$config" --can vcan0 --fast --duration 6 --quiet --control none --log-dir "$dir/$folder" "$@" \
    >"$dir/$folder.out" 2>&1 || fail "$folder: $(<"$dir/$folder.out")"
}
scenario load90 "$rate90"
run base
run load90 --scenario "$dir/load90.yaml"
# The largest rate the fault takes: the bus's capacity for the frame's worst-case length.
scenario probe 100000
if "$lauv_hil" run --config "$config" --can vcan0 --fast --duration 1 --quiet --control none --log-dir "$dir/probe" \
  --scenario "$dir/probe.yaml" >"$dir/probe.out" 2>&1; then
  fail "a flood beyond the bus was accepted"
fi
max_rate=$(grep -o 'at most [0-9]* such frames per second' "$dir/probe.out" | awk '{print $3}')
[[ -n $max_rate ]] || fail "no limit in the refusal: $(<"$dir/probe.out")"
max_rate=$((max_rate - 1))  # (the refusal rounds it)
# One flood at that limit stays under 100 % (its frames are shorter than the worst case): a
# second babbler on 0x002 at 1 kHz takes the bus past it.
scenario starve "$max_rate"
cat >>"$dir/starve.yaml" <<YAML
  - name: babble-too
    kind: flood
    target: {link: can}
    params: {frame: "002#0000000000000000", rate_hz: 1000}
    trigger: {at_s: 2}
    duration_s: 2
YAML
run starve --scenario "$dir/starve.yaml"
# The analysis told about the babblers: three at 1 kHz and one at 250 Hz (~88 % with the twins),
# from the start (the twins boot at 1 s, after the floods' first-step burst), as periodic
# messages of a copy of the DBC.
cat >"$dir/periodic.yaml" <<'YAML'
name: periodic-babblers
description: four periodic babblers the analysis is told about
faults:
YAML
for spec in 001:1000 002:1000 003:1000 004:250; do
  cat >>"$dir/periodic.yaml" <<YAML
  - name: babble-${spec%%:*}
    kind: flood
    target: {link: can}
    params: {frame: "${spec%%:*}#0000000000000000", rate_hz: ${spec##*:}}
YAML
done
run periodic --scenario "$dir/periodic.yaml"
dbc_source=$(dirname "$config")/../can-defs/lauv.dbc
{
  sed -n '1,/^BU_:/p' "$dbc_source"
  for n in 1 2 3 4; do printf '\nBO_ %d BABBLE%d: 8 OBC\n SG_ Data : 0|8@1+ (1,0) [0|255] "" MCU\n' "$n" "$n"; done
  sed -n '/^BU_:/,$p' "$dbc_source" | tail -n +2
  for n in 1 2 3; do printf 'BA_ "GenMsgCycleTime" BO_ %d 1;\n' "$n"; done
  printf 'BA_ "GenMsgCycleTime" BO_ 4 4;\n'
} >"$dir/babblers.dbc"
# (Exit 1: a babbler itself can miss its 1 ms period; the twins' messages are checked below.)
status=0
"$lauv_hil" bus-analysis --dbc "$dir/babblers.dbc" --json --jitter-ms 0.4 >"$dir/periodic.bounds.json" 2>"$dir/analysis.err" || status=$?
[[ $status -le 1 ]] || fail "bus-analysis (exit $status): $(<"$dir/analysis.err")"
"$lauv_hil" jitter "$dir/load90" >"$dir/jitter.txt" || fail "jitter: $(<"$dir/jitter.txt")"
# The on-board side's view: AHRS_Euler's periods in each capture, as `jitter` reads a can.log.
for run in base load90; do
  "$lauv_hil" jitter "$dir/$run/can.log" --json >"$dir/$run.periods.json" || fail "jitter $run: $(<"$dir/$run.periods.json")"
done
python3 - "$dir" "$rate90" "$max_rate" <<'PY'
import collections, json, sys
d, rate90, max_rate = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
epoch = 1700000000.0
def timing(run):
    return json.load(open(f"{d}/{run}/summary.json"))["bus"]["bus_timing"]
def frames(run):
    out = []
    for l in open(f"{d}/{run}/can.log"):
        stamp, _, frame = l.split()[:3]
        ident = int(frame.split("#")[0], 16)
        if ident < 0x20000000:
            out.append((float(stamp.strip("()")) - epoch, ident))
    return out
base, load = timing("base"), timing("load90")
assert 0.86 <= load["max_load_100ms"] <= 0.97, f"100-ms peak {load['max_load_100ms']}"
flood = load["ids"]["0x001"]
assert flood["frames"] >= 2 * rate90 - 2, flood
# Once its start is behind it (the fault engine hands the activation step's frames over at
# its end, a burst the bus drains at the flood's margin), each flood frame ends within two
# frame times of its nominal slot: it wins every arbitration, waiting at most for the frame
# already on the wire.
frame_s = 135 / 500000.0
late = max(t - (2.0 + round((t - frame_s - 2.0) * rate90) / rate90) for t, i in frames("load90") if i == 0x001 and 2.2 <= t < 3.9)
assert late <= 2 * frame_s + 2e-6, f"a flood frame {late * 1e3:.3f} ms after its slot"
beats = [f"0x{i:03X}" for i in range(0x701, 0x707)]
slow = max(load["ids"][b]["response_max_s"] for b in beats)
fast = max(base["ids"][b]["response_max_s"] for b in beats)
assert slow > 2 * fast, f"heartbeats: {slow * 1e3:.3f} ms with the flood, {fast * 1e3:.3f} ms without"
count_base = collections.Counter(i for _, i in frames("base"))
count_load = collections.Counter(i for _, i in frames("load90"))
for ident, n in count_base.items():
    assert abs(count_load[ident] - n) <= 1, f"0x{ident:03X}: {count_load[ident]} frames with the flood, {n} without"
assert all(n["queue_full_drops"] == 0 for n in load["nodes"]), load["nodes"]
print(f"ok: at {100 * load['max_load_100ms']:.1f} % ({rate90} Hz) each flood frame ends within {late * 1e3:.3f} ms of "
      f"its slot, the heartbeats take up to {slow * 1e3:.3f} ms (without it {fast * 1e3:.3f} ms), every twin frame still goes")
jitter = open(f"{d}/jitter.txt").read()
assert "CAN bus model (classic, 500000 bit/s)" in jitter and "EXCEEDED" in jitter, jitter
exceeded = [l.split()[1] for l in jitter.splitlines() if l.endswith("EXCEEDED")]
assert any(name.endswith("_Heartbeat") for name in exceeded), exceeded
print(f"ok: lauv-hil jitter flags {exceeded} above the DBC's analytic bounds")
periodic = timing("periodic")
bounds = {m["id"]: m for m in json.load(open(f"{d}/periodic.bounds.json"))["messages"]}
checked, worst = 0, 0.0
for key, m in periodic["ids"].items():
    ident = int(key, 16)
    if ident <= 4 or ident not in bounds:
        continue  # the babblers themselves (their first step comes as a burst)
    b = bounds[ident]
    assert b["schedulable"], f"{b['name']}: no bound ({b})"
    assert m["response_max_s"] <= b["response_s"], f"{b['name']}: {m['response_max_s']} s > its bound {b['response_s']} s"
    worst = max(worst, m["response_max_s"] / b["response_s"])
    checked += 1
assert checked >= 14 and 0.80 <= periodic["load"] / 0.88 <= 1.1, (checked, periodic["load"])
print(f"ok: with four periodic babblers ({100 * periodic['load']:.1f} % load) every twin ID ({checked}) stays within the "
      f"analysis told about them (worst at {100 * worst:.0f} % of its bound)")
def euler_periods(run):
    for m in json.load(open(f"{d}/{run}.periods.json"))["messages"]:
        if m["id_hex"] == "020":
            return m["period_s"]
p_base, p_load = euler_periods("base"), euler_periods("load90")
assert p_load["stddev"] > 3 * p_base["stddev"] and p_load["max"] > p_base["max"] + 2e-3, (p_base, p_load)
print(f"ok: AHRS_Euler's period on the on-board side: stddev {p_base['stddev'] * 1e3:.3f} ms without the flood, "
      f"{p_load['stddev'] * 1e3:.3f} ms with it (max {p_base['max'] * 1e3:.3f} -> {p_load['max'] * 1e3:.3f} ms)")
starve = timing("starve")
drops = {n["node"]: n["queue_full_drops"] for n in starve["nodes"] if n["queue_full_drops"] > 0}
assert drops, f"no queue overflowed: {starve['nodes']}"
euler = lambda run, a, b: sum(1 for t, i in frames(run) if i == 0x020 and a <= t < b)
during, before, after = euler("starve", 2.2, 3.9), euler("starve", 0.2, 1.9), euler("starve", 4.2, 5.9)
assert during < before / 4, f"AHRS_Euler in the flood: {during}, before: {before}"
assert after >= before - 2, f"AHRS_Euler after the flood: {after}, before: {before}"
print(f"ok: at the flood's limit ({max_rate} Hz) and a second babbler the queues overflow {drops}; AHRS_Euler {during} frames in 1.7 s "
      f"(before {before}), {after} after")
PY
pass "a babbling node: ~90 % load delays by priority and loses nothing; at its limit it starves the low IDs"
