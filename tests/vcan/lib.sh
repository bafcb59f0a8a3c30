# shellcheck shell=bash
# Helpers for the tests/vcan scripts (sourced, not run).
fail() {
  printf 'FAIL: %s\n' "$*" >&2
  exit 1
}
pass() { printf 'ok: %s\n' "$*"; }

# expect_eq WHAT EXPECTED ACTUAL
expect_eq() {
  [[ $2 == "$3" ]] || fail "$1: expected [$2], got [$3]"
  pass "$1"
}

# wait_for SECONDS COMMAND...: retries COMMAND every 0.05 s until it succeeds.
wait_for() {
  local deadline=$((SECONDS + $1))
  shift
  until "$@"; do
    ((SECONDS < deadline)) || return 1
    sleep 0.05
  done
}

# start_bridge LAUV_HIL CONFIG DIR: `lauv-hil run` on vcan0 in real time in the background,
# its control socket DIR/control.sock, its logs in DIR/run, stdout/stderr in DIR/bridge.out and
# DIR/bridge.err; sets $bridge to its pid.
start_bridge() {
  "$1" run --config "$2" --can vcan0 --realtime --quiet --control "$3/control.sock" --log-dir "$3/run" \
    >"$3/bridge.out" 2>"$3/bridge.err" &
  bridge=$!
}
