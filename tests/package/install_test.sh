#!/usr/bin/env bash
# install_test.sh BUILD_DIR: `cmake --install` into a temporary prefix, then, from / with no checkout
# around and LAUV_HIL_DATA unset, `lauv-hil trim` and a short `lauv-hil run --fast` find their
# config, DBC and magnetic model under PREFIX/share/lauv-hil; a config named by instance is found in
# $LAUV_HIL_DATA/config (what the service does); without share/lauv-hil the binaries say what they
# searched (exit 2) instead of falling back to the source tree. The tools installed as
# lauv-hil-* run from there on the installed lauv-hil and data, and the messages name them so.
set -uo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
source "$here/check.sh"
tmp=$(mktemp -d /tmp/lauv-install-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null || { echo "FAIL: cmake --install" >&2; exit 1; }
for f in bin/lauv-hil bin/lauv-onboard-demo bin/lauv-onboard-serial bin/lauv-candump-decode \
  share/lauv-hil/config/lauv.yaml share/lauv-hil/config/lauv-serial.yaml share/lauv-hil/config/dune-lauv-hil.ini \
  share/lauv-hil/config/scenarios/fin-jam.yaml share/lauv-hil/can-defs/lauv.dbc share/lauv-hil/magnetic/wmm2025.wmm \
  share/lauv-hil/web/index.html share/lauv-hil/web/app.js share/lauv-hil/web/style.css \
  share/lauv-hil/magnetic/wmm2025.wmm.cof share/man/man1/lauv-hil.1.gz share/bash-completion/completions/lauv-hil \
  lib/systemd/system/lauv-hil@.service lib/python3/dist-packages/lauv_hil_ctl.py; do
  [[ -s $prefix/$f ]] || fail "installed $f missing or empty"
done

cd /
unset LAUV_HIL_DATA LAUV_HIL_MAGNETIC_PATH
hil=$prefix/bin/lauv-hil
expect_status "installed --version" 0 "$hil" --version
expect_eq "installed --version" "$("$build/bin/lauv-hil" --version)" "$out"

# trim from /: the same equilibrium as the build's binary on the checkout's config.
expect_status "trim from /" 0 "$hil" trim --delta-s 0 --json
installed_trim=$out
reference_trim=$("$build/bin/lauv-hil" trim --delta-s 0 --json --config "$here/../../config/lauv.yaml")
expect_eq "trim from / against the checkout's" "$reference_trim" "$installed_trim"
expect_contains "trim result" '"u":1.55' "$installed_trim"

# run --fast from /: the serial twins on ptys (no CAN here), 2 s of virtual time, the logs written.
run_dir=$tmp/run
expect_status "run --fast from /" 0 "$hil" run --fast --duration 2 --quiet --control none \
  --set devices_on=serial --set "serial.tty_dir=$tmp/tty" --log-dir "$run_dir"
for f in summary.json truth.csv events.jsonl; do [[ -s $run_dir/$f ]] || fail "run: $f missing or empty"; done
[[ -e $run_dir/can.log ]] || fail "run: can.log missing"
expect_contains "summary.json" '"t_sim_s": 2.0' "$(cat "$run_dir/summary.json" 2>/dev/null)"
expect_contains "summary.json" '"steps": 200' "$(cat "$run_dir/summary.json" 2>/dev/null)"
expect_eq "truth.csv's last time" "2.000" "$(tail -1 "$run_dir/truth.csv" 2>/dev/null | cut -d, -f1)"
expect_eq "truth.csv's rows" "200" "$(($(wc -l <"$run_dir/truth.csv") - 1))"

# The installed Python client (PREFIX/lib/python3/dist-packages, /usr/... in the package) drives the
# installed daemon: README's pytest example, from / (the daemon finds lauv-serial in PREFIX/share).
expect_status "pytest with the installed lauv_hil_ctl" 0 env PYTHONPATH="$prefix/lib/python3/dist-packages" LAUV_HIL="$hil" \
  PYTHONDONTWRITEBYTECODE=1 /usr/bin/python3 -m pytest -q -p no:cacheprovider "$here/../python"

# A config by name from $LAUV_HIL_DATA/config, as the service's instance name (lauv-hil@slow).
mkdir -p "$tmp/etc/config"
printf 'extends: %s\nsimulation:\n  seed: 4242\n' "$prefix/share/lauv-hil/config/lauv.yaml" >"$tmp/etc/config/slow.yaml"
expect_status "run --config NAME from \$LAUV_HIL_DATA" 0 env LAUV_HIL_DATA="$tmp/etc" "$hil" run --config slow --fast \
  --duration 0.5 --quiet --control none --set devices_on=serial --set "serial.tty_dir=$tmp/tty2" --log-dir "$tmp/run2"
expect_contains "the named config was the one loaded" '4242' "$(cat "$tmp/run2/summary.json" "$tmp/run2/events.jsonl" 2>/dev/null)"

# The search order: the current folder (a checkout) before $LAUV_HIL_DATA before the prefix.
zg_config() { mkdir -p "$1/config" && printf 'extends: %s\nvehicle:\n  rigid_body:\n    z_G_m: %s\n' \
  "$prefix/share/lauv-hil/config/lauv.yaml" "$2" >"$1/config/lauv.yaml"; }
zg_config "$tmp/data" 0.02
zg_config "$tmp/checkout" 0.03
expect_status "trim with \$LAUV_HIL_DATA" 0 env LAUV_HIL_DATA="$tmp/data" "$hil" trim --delta-s 0 --json
expect_contains "\$LAUV_HIL_DATA/config/lauv.yaml before the prefix's" '"zg":0.02' "$out"
expect_status "trim in a checkout" 0 bash -c 'cd "$1" && LAUV_HIL_DATA="$2" "$3" trim --delta-s 0 --json' _ "$tmp/checkout" "$tmp/data" "$hil"
expect_contains "./config/lauv.yaml before \$LAUV_HIL_DATA's" '"zg":0.03' "$out"

# The installed on-board demo finds the installed DBC (it then fails on the missing CAN interface).
expect_status "onboard demo from /" 1 "$prefix/bin/lauv-onboard-demo" --can lauvnone0 --quiet
expect_contains "onboard demo got past the DBC" "lauvnone0" "$out"
# On a kernel without SocketCAN (this one), the messages name the installed tool, not tools/.
if [[ $out == *"no SocketCAN"* ]]; then
  expect_contains "onboard demo's hint" "run under lauv-hil-with-vcan" "$out"
  expect_status "run on CAN from /" 5 "$hil" run --fast --duration 0.5 --quiet --control none --log-dir "$tmp/run-can"
  expect_contains "run's hint" "(Address family not supported by protocol): this kernel has no SocketCAN; run under lauv-hil-with-vcan" "$out"
fi

# The decoder finds the installed DBC without --dbc, and keeps candump -x's direction flag.
printf '(1.0) vcan0 701#R T\n' >"$tmp/flagged.log"
expect_status "candump-decode without --dbc from /" 0 "$prefix/bin/lauv-candump-decode" "$tmp/flagged.log"
expect_eq "candump-decode's line" "(1.0) vcan0 T MCU_Heartbeat remote" "$(head -1 <<<"$out")"

# The tools, installed: each says its installed name and runs on the installed programs and data.
for tool in with-vcan plot-mission jitter-baseline rt-report; do
  expect_status "lauv-hil-$tool --help" 0 "$prefix/bin/lauv-hil-$tool" --help
  [[ $out == "usage: lauv-hil-$tool "* ]] || fail "lauv-hil-$tool --help: not its installed name: ${out:0:200}"
  [[ $out == *tools/* ]] && fail "lauv-hil-$tool --help names the tree's tools/: ${out:0:2000}"
done
if command -v gnuplot >/dev/null; then
  printf 't_s,depth_m,depth_ref_m,pitch_deg,pitch_ref_deg,heading_deg,heading_ref_deg,roll_deg\n0,0,2,0,5,10,20,0\n1,1,2,3,5,15,20,1\n' >"$tmp/onboard.csv"
  expect_status "lauv-hil-plot-mission" 0 "$prefix/bin/lauv-hil-plot-mission" "$tmp/onboard.csv" "$tmp/mission.png"
  [[ -s $tmp/mission.png ]] || fail "lauv-hil-plot-mission wrote no PNG"
fi
if command -v cyclictest >/dev/null && command -v jq >/dev/null && command -v column >/dev/null; then
  expect_status "lauv-hil-jitter-baseline --duration 1" 0 "$prefix/bin/lauv-hil-jitter-baseline" --duration 1 --out "$tmp/baseline"
  expect_contains "jitter-baseline's table" "lauv-hil step lateness" "$out"
  expect_status "lauv-hil-rt-report --phases idle" 0 "$prefix/bin/lauv-hil-rt-report" --phases idle --duration 1 --out "$tmp/rt"
  expect_eq "rt-report's idle phase" "true" "$(jq '.phases.idle != null' "$tmp/rt/report.json" 2>&1)"
else
  fail "cyclictest, jq or column missing (rt-tests jq bsdextrautils; tools/install-deps)"
fi

# No share/lauv-hil: a clear error naming what was searched, never the source tree.
mv "$prefix/share/lauv-hil" "$prefix/share/lauv-hil.away"
expect_status "trim without share/lauv-hil" 2 "$hil" trim --delta-s 0
expect_contains "trim's error" "config/lauv.yaml not found (searched /config/lauv.yaml, $prefix/share/lauv-hil/config/lauv.yaml" "$out"
# The magnetic model and the run's default DBC (a config naming none) are the installed ones, not the build's.
away_config=$prefix/share/lauv-hil.away/config/lauv.yaml
expect_status "sim without share/lauv-hil/magnetic" 2 "$hil" sim --config "$away_config" --duration 1
expect_contains "sim's error" "magnetic model 'wmm2025' in $prefix/share/lauv-hil/magnetic" "$out"
expect_status "run without share/lauv-hil/can-defs" 2 "$hil" run --config "$away_config" --set environment.magnetic_model=fixed \
  --fast --duration 0.5 --quiet --control none --set devices_on=serial --set "serial.tty_dir=$tmp/tty3" --log-dir "$tmp/run3"
expect_contains "run's error" "can-defs/lauv.dbc not found" "$out"
expect_status "onboard demo without share/lauv-hil" 2 "$prefix/bin/lauv-onboard-demo" --can lauvnone0 --quiet
expect_contains "onboard demo's error" "can-defs/lauv.dbc not found" "$out"
expect_status "candump-decode without share/lauv-hil" 2 "$prefix/bin/lauv-candump-decode" "$tmp/flagged.log"
expect_contains "candump-decode's error" "can-defs/lauv.dbc not found" "$out"
finish
