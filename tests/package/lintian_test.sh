#!/usr/bin/env bash
# lintian_test.sh BUILD_DIR: `cpack -G DEB` (what the build made, no rebuild), then lintian on the
# .deb: no error (E:) at all; the warnings and notes are printed for the record (README "Install,
# package, service" says why each one stays). Also the package's own facts lintian checks less
# strictly: a Maintainer off localhost, the DEP-5 copyright naming Apache-2.0 and the WMM's public
# domain, and a changelog whose top entry is this version.
set -uo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
source "$here/check.sh"
command -v lintian >/dev/null || { echo "FAIL: lintian is not installed (Debian package lintian; tools/install-deps)" >&2; exit 1; }
tmp=$(mktemp -d /tmp/lauv-lintian-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
version=$("$build/bin/lauv-hil" --version | cut -d' ' -f2)
expect_status "cpack -G DEB" 0 cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp"
deb=$tmp/lauv-hil_${version}_amd64.deb
[[ -s $deb ]] || { echo "FAIL: no $deb (cpack said: $out)" >&2; exit 1; }

report=$(lintian --display-info --no-tag-display-limit "$deb" 2>&1)
echo "$report" | grep -E '^[EWI]: ' | sed 's/^/lintian: /'
errors=$(grep -E '^E: ' <<<"$report")
expect_eq "lintian errors" "" "$errors"

maintainer=$(dpkg-deb -f "$deb" Maintainer)
[[ $maintainer == *@*.* && $maintainer != *localhost* ]] || fail "Maintainer '$maintainer' is no address off localhost"
copyright=$(dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/share/doc/lauv-hil/copyright)
expect_contains "copyright format" "Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/" "$copyright"
expect_contains "copyright license" "License: Apache-2.0" "$copyright"
expect_contains "copyright WMM" "Files: usr/share/lauv-hil/magnetic/*" "$copyright"
expect_contains "copyright WMM license" "License: public-domain" "$copyright"
changelog=$(dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/share/doc/lauv-hil/changelog.gz | zcat)
expect_eq "changelog's top entry" "lauv-hil ($version) unstable; urgency=medium" "$(head -1 <<<"$changelog")"
expect_contains "changelog's signature" " -- $maintainer  " "$changelog"
finish
