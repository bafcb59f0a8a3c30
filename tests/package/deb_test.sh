#!/usr/bin/env bash
# deb_test.sh BUILD_DIR: `cpack -G DEB` builds the package from what the build made (no rebuild);
# `dpkg-deb -c` lists the binaries, configs, DBC, magnetic model, man page, completion and unit
# under /usr; its Depends come from dpkg-shlibdeps (the runtime libraries); the unpacked binary
# runs from / and finds its data under the package's usr/share/lauv-hil; the tools the messages
# name are in it as lauv-hil-*, with a man page and a completion each; no binary holds a path of
# the build (source or build folder).
set -uo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
source "$here/check.sh"
tmp=$(mktemp -d /tmp/lauv-deb-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
version=$("$build/bin/lauv-hil" --version | cut -d' ' -f2)

expect_status "cpack -G DEB" 0 cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp"
deb=$tmp/lauv-hil_${version}_amd64.deb
[[ -s $deb ]] || { echo "FAIL: no $deb (cpack said: $out)" >&2; exit 1; }

listing=$(dpkg-deb -c "$deb" | awk '{print $6}')
for f in ./usr/bin/lauv-hil ./usr/bin/lauv-onboard-demo ./usr/bin/lauv-onboard-serial ./usr/bin/lauv-candump-decode \
  ./usr/share/lauv-hil/config/lauv.yaml ./usr/share/lauv-hil/config/lauv-3fin.yaml ./usr/share/lauv-hil/config/lauv-serial.yaml \
  ./usr/share/lauv-hil/config/lauv-bench.yaml ./usr/share/lauv-hil/config/dune-lauv-hil.ini \
  ./usr/share/lauv-hil/config/scenarios/fin-jam.yaml ./usr/share/lauv-hil/can-defs/lauv.dbc \
  ./usr/share/lauv-hil/magnetic/wmm2025.wmm ./usr/share/lauv-hil/magnetic/wmm2025.wmm.cof \
  ./usr/share/man/man1/lauv-hil.1.gz ./usr/share/bash-completion/completions/lauv-hil \
  ./usr/lib/systemd/system/lauv-hil@.service ./usr/share/doc/lauv-hil/README.md \
  ./usr/share/doc/lauv-hil/copyright ./usr/share/doc/lauv-hil/changelog.gz ./usr/libexec/lauv-hil/lauv-rt-probe \
  ./usr/lib/python3/dist-packages/lauv_hil_ctl.py; do
  grep -qxF "$f" <<<"$listing" || fail "the package lacks $f"
done
grep -q '^\./usr/local/' <<<"$listing" && fail "the package installs under /usr/local"
for program in lauv-hil lauv-onboard-demo lauv-onboard-serial lauv-candump-decode \
  lauv-hil-with-vcan lauv-hil-plot-mission lauv-hil-jitter-baseline lauv-hil-rt-report; do
  for f in ./usr/bin/$program ./usr/share/man/man1/$program.1.gz ./usr/share/bash-completion/completions/$program; do
    grep -qxF "$f" <<<"$listing" || fail "the package lacks $f"
  done
done

expect_eq "Package" "lauv-hil" "$(dpkg-deb -f "$deb" Package)"
expect_eq "Version" "$version" "$(dpkg-deb -f "$deb" Version)"
depends=$(dpkg-deb -f "$deb" Depends)
for lib in libode8 libyaml-cpp0.7 libgeographiclib23 libfmt9 libstdc++6 libc6 iproute2 python3 libjs-chart.js; do
  expect_contains "Depends" "$lib" "$depends"
done

# The unit as shipped: one run per config name, quiet, restarted on failure, state in /var/lib.
unit=$(dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/lib/systemd/system/lauv-hil@.service)
expect_contains "unit ExecStart" 'ExecStart=lauv-hil run --config %i --quiet --set serial.tty_dir=/run/lauv-hil/%i/tty $LAUV_HIL_ARGS' "$unit"
expect_contains "unit DynamicUser" "DynamicUser=yes" "$unit"
expect_contains "unit Restart" "Restart=on-failure" "$unit"
expect_contains "unit StateDirectory" "StateDirectory=lauv-hil/%i" "$unit"
expect_contains "unit WorkingDirectory" "WorkingDirectory=/var/lib/lauv-hil/%i" "$unit"

# Unpacked (not installed: no root needed), the stripped binary runs from / on its own data.
dpkg-deb -x "$deb" "$tmp/root"
source_dir=$(cd "$here/../.." && pwd)
for binary in "$tmp"/root/usr/bin/lauv-hil "$tmp"/root/usr/bin/lauv-onboard-* "$tmp"/root/usr/bin/lauv-candump-decode \
  "$tmp"/root/usr/libexec/lauv-hil/lauv-rt-probe; do
  paths=$(strings -a "$binary" | grep -F -e "$source_dir" -e "$build" | head -3)
  expect_eq "build paths in ${binary#"$tmp"/root}" "" "$paths"
done
cd /
unset LAUV_HIL_DATA LAUV_HIL_MAGNETIC_PATH
expect_status "unpacked --version" 0 "$tmp/root/usr/bin/lauv-hil" --version
expect_eq "unpacked --version" "lauv-hil $version" "$out"
expect_status "unpacked trim from /" 0 "$tmp/root/usr/bin/lauv-hil" trim --delta-s 0 --json
expect_contains "unpacked trim" '"u":1.55' "$out"
finish
