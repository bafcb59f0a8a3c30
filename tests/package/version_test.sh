#!/usr/bin/env bash
# version_test.sh BUILD_DIR SOURCE_DIR VERSION: one version, project(VERSION) in CMakeLists.txt:
# every program prints "NAME VERSION" for --version (exit 0), the DBC's VERSION line and the
# man page say the same, and no source file but CMakeLists.txt spells the version by hand.
set -uo pipefail
build=$(cd "$1" && pwd)
source_dir=$(cd "$2" && pwd)
version=$3
here=$(cd "$(dirname "$0")" && pwd)
source "$here/check.sh"
for program in lauv-hil lauv-onboard-demo lauv-onboard-serial lauv-candump-decode wmm-convert; do
  expect_status "$program --version" 0 "$build/bin/$program" --version
  expect_eq "$program --version" "$program $version" "$out"
done
expect_eq "the DBC's VERSION" "VERSION \"lauv-hil $version\"" "$(grep '^VERSION ' "$source_dir/can-defs/lauv.dbc")"
expect_contains "the man page's version" "\"lauv-hil $version\"" "$(head -5 "$build/share/man/lauv-hil.1")"
# Hand-written copies of the version (the DBC's line is checked above; tests/package reads it).
if git -C "$source_dir" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  copies=$(cd "$source_dir" && { git grep -n -F "\"$version\"" -- ':!CMakeLists.txt' ':!can-defs/lauv.dbc';
    git grep -n -F "lauv-hil $version" -- ':!can-defs/lauv.dbc'; })
else  # a source tarball: the same over the files, the build folders left out
  copies=$(cd "$source_dir" && { grep -rn -F "\"$version\"" --exclude-dir='build*' --exclude=CMakeLists.txt --exclude=lauv.dbc .;
    grep -rn -F "lauv-hil $version" --exclude-dir='build*' --exclude=lauv.dbc .; })
fi
expect_eq "hand-written copies of the version" "" "$copies"
finish
