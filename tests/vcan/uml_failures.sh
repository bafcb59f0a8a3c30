#!/usr/bin/env bash
# with-vcan WITH_VCAN (UML path): LAUV_UML_TIMEOUT_S ends a run that takes too
# long with status 125 and a clear message; SIGTERM ends a running UML promptly
# with status 143; neither leaves UML processes or temp files behind.
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"
wv=$1

base=$(mktemp -d)
trap 'rm -rf "$base"' EXIT
export TMPDIR=$base/tmp # with-vcan's temp files and UML's uml_dir go here
mkdir "$TMPDIR"
uml_left() { pgrep -f "uml_dir=$TMPDIR/" >/dev/null; }
tmp_left() { [[ -n $(ls -A "$TMPDIR") ]]; }

status=0
start=$SECONDS
LAUV_UML_TIMEOUT_S=5 "$wv" -- sleep 100 2>"$base/err" || status=$?
err=$(cat "$base/err")
expect_eq "timeout: exit status" 125 "$status"
grep -q 'timed out after 5 s' <<<"$err" || fail "no clear timeout message: $err"
((SECONDS - start < 30)) || fail "timeout took $((SECONDS - start)) s"
! uml_left || fail "UML processes left after the timeout"
! tmp_left || fail "temp files left after the timeout: $(ls -A "$TMPDIR")"
pass "timeout"

marker=$base/started
"$wv" -- sh -c "touch '$marker'; sleep 100" &
pid=$!
wait_for 60 test -e "$marker" || fail "COMMAND never started"
start=$SECONDS
kill -TERM "$pid"
status=0
wait "$pid" || status=$?
expect_eq "SIGTERM: exit status" 143 "$status"
((SECONDS - start < 15)) || fail "SIGTERM took $((SECONDS - start)) s"
wait_for 5 eval '! uml_left' || fail "UML processes left after SIGTERM: $(pgrep -af "uml_dir=$TMPDIR/")"
! tmp_left || fail "temp files left after SIGTERM: $(ls -A "$TMPDIR")"
pass "SIGTERM"
