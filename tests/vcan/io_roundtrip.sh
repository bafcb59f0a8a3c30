#!/usr/bin/env bash
# with-vcan WITH_VCAN: arguments (spaces, quotes, globs, empty), exported
# variables and functions, umask and working directory reach COMMAND in UML
# (of LAUV_UML_MEM=256M); its stdout and stderr come out on with-vcan's stdout
# and stderr, separately.
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"
wv=$1
report=$(cd "$(dirname "$0")" && pwd)/report.sh

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir "$work/a dir"
cd "$work/a dir"
export WV_TEST_VAR=$'two  words, a \'quote\', a "dq" and\na newline'
wv_test_fn() { echo "exported function"; }
export -f wv_test_fn
export cmd='c m d' ifaces=i tmp=/t # names with-vcan uses itself
umask 027

status=0
LAUV_UML_MEM=256M "$wv" -- "$report" 'a b' "it's" '"dq"' '$HOME' '*' '' 'back\slash' ' lead' >"$work/out" 2>"$work/err" </dev/null ||
  status=$?
expect_eq "exit status" 0 "$status"
expect_eq "stdout" "arg=[a b]
arg=[it's]
arg=[\"dq\"]
arg=[\$HOME]
arg=[*]
arg=[]
arg=[back\\slash]
arg=[ lead]
nargs=8
cwd=$work/a dir
var=[$WV_TEST_VAR]
same names as with-vcan's=[c m d|i|/t]
fn=exported function
umask=0027
mem=256M
in_uml=1 force=unset
stdin=0
stdout=notty" "$(cat "$work/out")"
expect_eq "stderr" "to-stderr" "$(cat "$work/err")"
