#!/usr/bin/env bash
# man_completion_test.sh BUILD_DIR: the installed man page and bash completion stay true to the
# binary: every subcommand and every option of `lauv-hil SUB --help` is in lauv-hil(1), which
# renders without groff warnings and carries the binary's version; the completion offers the
# subcommands, their options, ctl's commands and the installed config names. Every other installed
# program has a page (every option of its --help in it, SEE ALSO citing every other page of the
# package) and a completion under its own name that offers its options.
set -uo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
source "$here/check.sh"
tmp=$(mktemp -d /tmp/lauv-man-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null || { echo "FAIL: cmake --install" >&2; exit 1; }
hil=$prefix/bin/lauv-hil
cd /

page=$(zcat "$prefix/share/man/man1/lauv-hil.1.gz")
warnings=$(groff -man -Tutf8 -ww -z <<<"$page" 2>&1)
expect_eq "groff warnings" "" "$warnings"
expect_contains "man page version" ".TH LAUV-HIL 1 \"2026-12\" \"$("$hil" --version)\"" "$page"
text=${page//\\-/-}  # roff's \- is a plain hyphen-minus
subcommands=$("$hil" --help | awk '/^Subcommands:/ { on = 1; next } on && /^  [a-z]/ { print $1 }')
[[ -n $subcommands ]] || fail "no subcommands in lauv-hil --help"
for sub in $subcommands; do
  grep -qxF ".SS $sub" <<<"$page" || fail "lauv-hil(1) has no section for '$sub'"
  options=$("$hil" "$sub" --help | awk '/^Options:/ { on = 1; next } on && /^  -/ { n = split($1, a, ","); for (i = 1; i <= n; i++) print a[i] }')
  [[ -n $options ]] || fail "no options in lauv-hil $sub --help"
  for opt in $options; do
    [[ $text == *"$opt"* ]] || fail "lauv-hil(1) does not mention '$sub $opt'"
  done
done

programs=(lauv-hil lauv-onboard-demo lauv-onboard-serial lauv-candump-decode
  lauv-hil-with-vcan lauv-hil-plot-mission lauv-hil-jitter-baseline lauv-hil-rt-report)
installed=$(cd "$prefix/bin" && ls)
expect_eq "installed programs" "$(printf '%s\n' "${programs[@]}" | sort)" "$(sort <<<"$installed")"
see_also() { zcat "$prefix/share/man/man1/$1.1.gz" | sed -n '/^\.SH SEE ALSO/,/^\.SH/p' | sed 's/\\-/-/g'; }
for program in "${programs[@]}"; do
  refs=$(see_also "$program")
  for other in "${programs[@]}"; do
    [[ $other == "$program" ]] && continue
    grep -qxF ".BR $other (1)," <<<"$refs" || grep -qxF ".BR $other (1)" <<<"$refs" ||
      fail "$program(1)'s SEE ALSO does not cite $other(1)"
  done
done

# The other installed programs: a page each, rendering cleanly, with the version and every option of --help.
for program in lauv-onboard-demo lauv-onboard-serial lauv-candump-decode; do
  other=$(zcat "$prefix/share/man/man1/$program.1.gz") || { fail "no man page for $program"; continue; }
  expect_eq "groff warnings ($program)" "" "$(groff -man -Tutf8 -ww -z <<<"$other" 2>&1)"
  expect_contains "$program(1) version" "\"lauv-hil $("$prefix/bin/$program" --version | awk '{print $NF}')\"" "$other"
  other_text=${other//\\-/-}
  options=$("$prefix/bin/$program" --help | awk '/^Options:/ { on = 1; next } on && /^  -/ { n = split($1, a, ","); for (i = 1; i <= n; i++) print a[i] }' | sed 's/{.*//')
  [[ -n $options ]] || fail "no options in $program --help"
  for opt in $options; do
    [[ $other_text == *"$opt"* ]] || fail "$program(1) does not mention '$opt'"
  done
done

for program in "${programs[@]}"; do
  [[ -s $prefix/share/bash-completion/completions/$program ]] || fail "no bash completion for $program"
done
source "$prefix/share/bash-completion/completions/lauv-hil"
# Each other program: its page has every option its completion offers, and the completion has every
# option of the CLI11 programs' option tables.
for program in "${programs[@]:1}"; do
  [[ $(complete -p "$program" 2>/dev/null) == *"-F _lauv_hil_program"* ]] || fail "the completion does not complete $program"
  COMP_WORDS=("$prefix/bin/$program" "-"); COMP_CWORD=1; COMPREPLY=(); _lauv_hil_program
  offered=" ${COMPREPLY[*]} "
  ((${#COMPREPLY[@]} >= 1)) || fail "completing '$program -' offers nothing"
  page=$(zcat "$prefix/share/man/man1/$program.1.gz") || { fail "no man page for $program"; continue; }
  expect_eq "groff warnings ($program)" "" "$(groff -man -Tutf8 -ww -z <<<"$page" 2>&1)"
  expect_contains "$program(1) version" "\"lauv-hil $("$hil" --version | awk '{print $NF}')\"" "$page"
  for opt in "${COMPREPLY[@]}"; do
    [[ ${page//\\-/-} == *"$opt"* ]] || fail "$program(1) does not mention '$opt' (from its --help)"
  done
  if [[ $program != lauv-hil-* ]]; then
    for opt in $("$prefix/bin/$program" --help | awk '/^Options:/ { on = 1; next } on && /^  -/ { n = split($1, a, ","); for (i = 1; i <= n; i++) print a[i] }' | sed 's/{.*//'); do
      [[ $offered == *" $opt "* ]] || fail "completing '$program -' does not offer '$opt': $offered"
    done
  fi
done
complete_line() { COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); COMPREPLY=(); _lauv_hil; echo "${COMPREPLY[*]}"; }
expect_eq "complete 'lauv-hil '" "trim sim config run ctl jitter replay bus-analysis campaign --help --version" "$(complete_line "$hil" "")"
expect_eq "complete 'lauv-hil ru'" "run" "$(complete_line "$hil" ru)"
expect_eq "complete 'lauv-hil replay --lo'" "--loop --log-interface --log-dir --log-max-mb --log-keep" "$(complete_line "$hil" replay --lo)"
expect_eq "complete 'lauv-hil run --fa'" "--fast" "$(complete_line "$hil" run --fa)"
expect_eq "complete 'lauv-hil run --rt'" "--rt --rt-priority" "$(complete_line "$hil" run --rt)"
expect_eq "complete 'lauv-hil run --pc'" "--pcap" "$(complete_line "$hil" run --pc)"
mkdir -p "$tmp/caps" && touch "$tmp/caps/a.pcapng"
expect_eq "complete 'lauv-hil run --pcap DIR/'" "$tmp/caps/a.pcapng" "$(complete_line "$hil" run --pcap "$tmp/caps/")"
expect_eq "complete 'lauv-hil trim --theta'" "--theta-deg" "$(complete_line "$hil" trim --theta)"
expect_eq "complete 'lauv-hil ctl st'" "status" "$(complete_line "$hil" ctl st)"
expect_eq "complete 'lauv-hil ctl '" "add-fault clear-fault devices faults help links pause raw resume set status timing" \
  "$(complete_line "$hil" ctl "")"
expect_eq "complete 'lauv-hil run --config lauv-'" "lauv-3fin lauv-bench lauv-serial" "$(complete_line "$hil" run --config lauv-)"
finish
