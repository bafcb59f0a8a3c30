#!/usr/bin/env bash
# Runs inside `with-vcan -i vcan0` (UML), whose kernel has CAN: a nested
# with-vcan WITH_VCAN takes the host path, creates vcan7 for its command and
# deletes it afterwards, returns the command's status (and cleans up) when it
# fails, reuses (and keeps) an existing vcan, refuses a non-vcan, and cleans up
# on SIGTERM. (Few processes: each costs ~0.1 s or more in UML.)
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"
wv=$1
expect_eq LAUV_IN_UML 1 "${LAUV_IN_UML:-}"
exists() { [[ -e /sys/class/net/$1 ]]; }
err=$(mktemp)
trap 'rm -f "$err"' EXIT

! exists vcan7 || fail "vcan7 exists before the test"
out=$("$wv" -v -i vcan7 -- ip -details link show vcan7 2>"$err") || fail "inner with-vcan failed: $(<"$err")"
[[ $out =~ ^[0-9]+:\ vcan7:\ \<NOARP,UP,LOWER_UP\> ]] || fail "vcan7 not up in: $out"
[[ $out =~ $'\n'\ +vcan(\ |$) ]] || fail "vcan7 is not a vcan: $out"
[[ $(<"$err") == *"created vcan7"* ]] || fail "inner with-vcan did not create vcan7: $(<"$err")"
[[ $(<"$err") != *"User-Mode Linux"* ]] || fail "inner with-vcan booted UML: $(<"$err")"
pass "inner with-vcan created vcan7 on the host path"
! exists vcan7 || fail "vcan7 still exists after the inner with-vcan"
pass "vcan7 deleted afterwards"

status=0
# (cmd, ip: names with-vcan uses itself; the command gets the caller's values)
cmd='a b' ip=c "$wv" -i vcan8 -i vcan9 -- \
  sh -c 'test -e /sys/class/net/vcan8 && test -e /sys/class/net/vcan9 && test "$cmd|$ip" = "a b|c" && exit 5' ||
  status=$?
expect_eq "host path exit status" 5 "$status"
if exists vcan8 || exists vcan9; then fail "vcan8/vcan9 left behind after a failing command"; fi
pass "vcan8, vcan9 deleted after a failing command"

exists vcan0 || fail "outer with-vcan's vcan0 is missing"
ip link set dev vcan0 down
"$wv" -v -i vcan0 -- sh -c 'ip link show vcan0 | grep -q "[<,]UP[,>]"' 2>"$err" ||
  fail "existing vcan0 not brought up: $(<"$err")"
[[ $(<"$err") == *"using existing vcan vcan0"* ]] || fail "vcan0 not reused: $(<"$err")"
exists vcan0 || fail "existing vcan0 was deleted"
pass "existing vcan0 reused, brought up and kept"

status=0
"$wv" -i lo -- true 2>"$err" || status=$?
expect_eq "non-vcan interface: exit status" 125 "$status"
[[ $(<"$err") == *"lo exists and is not a vcan"* ]] || fail "no clear message: $(<"$err")"
pass "non-vcan lo refused"

# SIGTERM to the process group (with-vcan and its command): cleanup still runs.
setsid "$wv" -i vcan6 -- sleep 60 2>/dev/null &
pid=$!
wait_for 30 exists vcan6 || fail "vcan6 never appeared"
kill -TERM -- -"$pid"
status=0
wait "$pid" || status=$?
expect_eq "SIGTERM exit status" 143 "$status"
! exists vcan6 || fail "vcan6 left behind after SIGTERM"
pass "vcan6 deleted after SIGTERM"
