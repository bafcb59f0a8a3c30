#!/usr/bin/env bash
# with-vcan WITH_VCAN: COMMAND's exit status (7) is with-vcan's, and its stdout
# streams live: a line printed 2 s before COMMAND ends arrives >= 1.5 s before
# the last one.
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"
wv=$1

times=$(mktemp)
trap 'rm -f "$times"' EXIT
status=0
"$wv" -- sh -c 'echo early; sleep 2; echo late; exit 7' |
  while IFS= read -r line; do echo "$EPOCHREALTIME $line"; done >"$times" ||
  status=${PIPESTATUS[0]}
expect_eq "exit status" 7 "$status"
expect_eq "lines" "early late" "$(awk '{ printf "%s%s", sep, $2; sep = " " }' "$times")"
awk 'NR == 1 { t = $1 } NR == 2 { exit !($1 - t >= 1.5) }' "$times" ||
  fail "output is not live: $(cat "$times")"
pass "stdout streams live"
