#!/usr/bin/env bash
# with-vcan WITH_VCAN: bad interface names and bad options exit 2 with the
# usage on stderr, before anything is set up; --help prints it and exits 0.
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"
wv=$1

err=$(mktemp)
trap 'rm -f "$err"' EXIT
expect_status_2() { # DESCRIPTION ARGS...
  local what=$1 status=0
  shift
  "$wv" "$@" >/dev/null 2>"$err" || status=$?
  expect_eq "$what: exit status" 2 "$status"
  grep -q '^usage: with-vcan' "$err" || fail "$what: no usage on stderr: $(cat "$err")"
}
expect_status_2 "name with a space" -i 'vcan 0' -- true
expect_status_2 "name with a slash" -i vcan/0 -- true
expect_status_2 "16-character name" -i abcdefghijklmnop -- true
expect_status_2 "empty name" -i '' -- true
expect_status_2 "second name bad" -i vcan0 -i 'v$x' -- true
expect_status_2 "--interface= bad" --interface='a;b' -- true
expect_status_2 "unknown option" --frobnicate -- true
expect_status_2 "-i without a name" -i
expect_status_2 "no command" -i vcan0 --
grep -q "bad interface name 'v\$x'" <(LAUV_WITH_VCAN_FORCE_UML=1 "$wv" -i 'v$x' true 2>&1) ||
  fail "no clear message for a bad name"
pass "bad name message"

status=0
LAUV_UML_MEM=lots LAUV_WITH_VCAN_FORCE_UML=1 "$wv" -- true 2>"$err" || status=$?
expect_eq "bad LAUV_UML_MEM: exit status" 2 "$status"

out=$("$wv" --help)
grep -q '^usage: with-vcan \[-i IFACE ...\]' <<<"$out" || fail "--help: $out"
pass "--help"
