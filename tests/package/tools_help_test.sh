#!/usr/bin/env bash
# tools_help_test.sh SOURCE_DIR: every script in tools/ answers --help and -h with its usage
# (exit 0, stdout starting "usage: ...NAME") instead of starting its job: the programs a job
# would start (cmake, apt-get, sudo, dpkg-query, gnuplot, linux, ip, modprobe, cyclictest, clang, debootstrap)
# are stubs on PATH that log being called, and that log must stay empty.
set -uo pipefail
source_dir=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
source "$here/check.sh"
tmp=$(mktemp -d /tmp/lauv-tools-help.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/stubs"
for program in cmake ctest apt-get sudo dpkg-query gnuplot linux ip modprobe insmod cyclictest clang clang++ stress-ng debootstrap chroot mount; do
  printf '#!/bin/sh\necho "%s $*" >>"%s/started"\nexit 99\n' "$program" "$tmp" >"$tmp/stubs/$program"
  chmod +x "$tmp/stubs/$program"
done

tools=0
for tool in "$source_dir"/tools/*; do
  [[ -f $tool && -x $tool ]] || continue
  name=$(basename "$tool")
  tools=$((tools + 1))
  for flag in --help -h; do
    : >"$tmp/started"
    status=0
    PATH="$tmp/stubs:$PATH" LAUV_BUILD_DIR="$tmp/no-build" timeout 20 "$tool" "$flag" >"$tmp/out" 2>"$tmp/err" || status=$?
    [[ $status -eq 0 ]] || fail "tools/$name $flag: exit status $status: $(head -c 500 "$tmp/err")"
    first=$(head -1 "$tmp/out")
    [[ $first =~ ^usage:\ (tools/)?$name( |$) ]] || fail "tools/$name $flag: first line is not its usage: '$first'"
    [[ $(wc -l <"$tmp/out") -ge 3 ]] || fail "tools/$name $flag: a usage line and no more"
    [[ -s $tmp/started ]] && fail "tools/$name $flag started the job: $(cat "$tmp/started")"
  done
done
((tools >= 12)) || fail "only $tools scripts found in tools/"
echo "$tools scripts answered --help and -h"
finish
