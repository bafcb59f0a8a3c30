#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0 -i vcan1` (UML): both interfaces are vcans and
# up, lo is up, and frames sent with cansend come back from candump exactly,
# each on its own interface only. (Few processes: each costs ~0.1 s in UML.)
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"

expect_eq LAUV_IN_UML 1 "${LAUV_IN_UML:-}"
for ifc in vcan0 vcan1 lo; do
  info=$(ip -details link show dev "$ifc")
  [[ $info =~ ^[0-9]+:\ $ifc:\ \<([A-Z_,]*)\> ]] || fail "no $ifc: $info"
  [[ ,${BASH_REMATCH[1]}, == *,UP,* ]] || fail "$ifc is not up: $info"
  if [[ $ifc == lo ]]; then
    pass "lo is up"
  else
    [[ $info =~ $'\n'\ +vcan(\ |$) ]] || fail "$ifc is not a vcan: $info"
    pass "$ifc is an up vcan"
  fi
done

dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
timeout 60 candump -L -n 3 vcan1 >"$dir/vcan1.log" &
dump1=$!
timeout 60 candump -L -n 1 vcan0 >"$dir/vcan0.log" &
dump0=$!
# Both candumps have their receivers registered before anything is sent.
receivers() {
  local list
  list=$(</proc/net/can/rcvlist_all)
  [[ $list =~ $'\n'\ +vcan0\  && $list =~ $'\n'\ +vcan1\  ]]
}
wait_for 30 receivers || fail "candump did not start: $(</proc/net/can/rcvlist_all)"

cansend vcan0 321#CAFE
cansend vcan1 123#DEADBEEF
cansend vcan1 1ABCDEF0#0011
cansend vcan1 5A1#1122334455667788
wait "$dump1" || fail "candump vcan1 exited with $?"
wait "$dump0" || fail "candump vcan0 exited with $?"

# candump -L lines: "(SECONDS.MICROSECONDS) IFACE ID#DATA"
strip_times() {
  local line out=
  while IFS= read -r line; do
    [[ $line =~ ^\([0-9]+\.[0-9]{6}\)\ (.*)$ ]] || fail "not a candump -L line: [$line]"
    out+=${out:+$'\n'}${BASH_REMATCH[1]}
  done <"$1"
  printf '%s' "$out"
}
expect_eq "frames on vcan1" "vcan1 123#DEADBEEF
vcan1 1ABCDEF0#0011
vcan1 5A1#1122334455667788" "$(strip_times "$dir/vcan1.log")"
expect_eq "frames on vcan0" "vcan0 321#CAFE" "$(strip_times "$dir/vcan0.log")"
