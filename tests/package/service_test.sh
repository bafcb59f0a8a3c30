#!/usr/bin/env bash
# service_test.sh BUILD_DIR: lauv-hil@.service as installed. systemd-analyze checks the unit (its
# syntax, every directive, that ExecStart's program is on the installed system's path), and its
# start is carried out as systemd would for `lauv-hil@lauv-serial`: the unit's Environment,
# WorkingDirectory and ExecStart with %i and $LAUV_HIL_ARGS expanded, from / with nothing but the
# installed tree (this machine's PID 1 is not systemd: the unit is not started by systemd itself).
# `systemd-analyze security` rates its sandbox (a dynamic user, no capabilities, the file system
# read-only but for its state and runtime folders): exposure 4.5 at most.
set -uo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
source "$here/check.sh"
tmp=$(mktemp -d /tmp/lauv-service-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
root=$tmp/root
DESTDIR=$root cmake --install "$build" --prefix /usr >/dev/null || { echo "FAIL: cmake --install" >&2; exit 1; }
unit=$(find "$root" -name 'lauv-hil@.service' | head -1)
[[ -n $unit ]] || { echo "FAIL: no lauv-hil@.service installed" >&2; exit 1; }

if command -v systemd-analyze >/dev/null; then
  expect_status "systemd-analyze verify" 0 systemd-analyze verify --man=no --recursive-errors=no --root="$root" "$unit"
  expect_eq "systemd-analyze's complaints" "" "$out"
  expect_status "systemd-analyze security" 0 systemd-analyze security --offline=yes --root="$root" --no-pager lauv-hil@lauv.service
  exposure=$(sed -n 's/.*Overall exposure level for lauv-hil@lauv.service: \([0-9.]*\).*/\1/p' <<<"$out")
  [[ -n $exposure ]] || fail "systemd-analyze security printed no exposure: ${out: -500}"
  [[ -n $exposure ]] && awk -v e="$exposure" 'BEGIN { exit !(e <= 4.5) }' || fail "exposure $exposure > 4.5: $out"
  echo "systemd-analyze security: exposure $exposure"
else
  fail "systemd-analyze is not installed (Debian package systemd)"
fi
unit_text=$(cat "$unit")
for line in DynamicUser=yes SupplementaryGroups=dialout CapabilityBoundingSet= ProtectSystem=strict PrivateTmp=yes \
  RestrictRealtime=yes NoNewPrivileges=yes; do
  grep -qxF "$line" <<<"$unit_text" || fail "the unit lacks $line"
done

# The unit's lines, as systemd reads them for the instance lauv-serial.
instance=lauv-serial
value() { sed -n "s/^$1=//p" "$unit"; }
expect_eq "Restart" "on-failure" "$(value Restart)"
expect_eq "StateDirectory" "lauv-hil/%i" "$(value StateDirectory)"
expect_eq "RuntimeDirectory" "lauv-hil/%i" "$(value RuntimeDirectory)"
mkdir -p "$tmp/run/lauv-hil/$instance"  # RuntimeDirectory= makes it; systemd's /run here
state_dir=$tmp/var/lib/lauv-hil/$instance  # StateDirectory= makes it; systemd's /var/lib here
mkdir -p "$state_dir"
workdir=$(value WorkingDirectory)
expect_eq "WorkingDirectory" "/var/lib/lauv-hil/%i" "$workdir"
exec_start=$(value ExecStart)
exec_start=${exec_start//%i/$instance}
declare -A env=()
while IFS= read -r assignment; do env[${assignment%%=*}]=${assignment#*=}; done < <(value Environment)
expect_eq "LAUV_HIL_DATA" "/etc/lauv-hil" "${env[LAUV_HIL_DATA]-}"
# What an operator adds with `systemctl edit` (Environment=LAUV_HIL_ARGS=...): a short fast run here.
args="--fast --duration 2"
exec_start=${exec_start//\$LAUV_HIL_ARGS/$args}
[[ $exec_start == *"--set serial.tty_dir=/run/lauv-hil/$instance/tty"* ]] || fail "ExecStart names no tty folder of its own: $exec_start"
exec_start=${exec_start//\/run\/lauv-hil/$tmp/run/lauv-hil}
read -r -a command <<<"$exec_start"
expect_eq "ExecStart program" "lauv-hil" "${command[0]}"
# systemd's search path for a bare name, on the installed tree; /etc/lauv-hil has no config here,
# so the package's share/lauv-hil/config/lauv-serial.yaml is the one found.
(cd "$state_dir" && env -i PATH="$root/usr/local/bin:$root/usr/bin" LAUV_HIL_DATA="$tmp/etc/lauv-hil" \
  "$root/usr/bin/${command[0]}" "${command[@]:1}") >"$tmp/out" 2>&1
status=$?
expect_eq "the service's run: exit status" "0" "$status"
summary=$(ls "$state_dir"/runs/run-*/summary.json 2>/dev/null | head -1)
[[ -n $summary ]] || fail "no run folder in the service's working directory: $(cat "$tmp/out")"
[[ -n $summary ]] && expect_contains "summary.json" '"t_sim_s": 2.0' "$(cat "$summary")"
[[ -L $state_dir/runs/latest ]] || fail "runs/latest is not a symlink in the working directory"
finish
