#!/usr/bin/env bash
# Helper for io_roundtrip.sh, run inside UML: prints what it sees.
printf 'arg=[%s]\n' "$@"
echo "nargs=$#"
echo "cwd=$PWD"
echo "var=[${WV_TEST_VAR-unset}]"
echo "same names as with-vcan's=[${cmd-unset}|${ifaces-unset}|${tmp-unset}]"
echo "fn=$(wv_test_fn 2>&1)"
echo "umask=$(umask)"
read -r _ mem_kb _ </proc/meminfo # MemTotal
((mem_kb > 150000 && mem_kb <= 256 * 1024)) && echo "mem=256M" || echo "mem=${mem_kb}kB"
echo "in_uml=${LAUV_IN_UML-unset} force=${LAUV_WITH_VCAN_FORCE_UML-unset}"
[[ -t 0 ]] && echo "stdin=tty" || echo "stdin=$(wc -c)"
[[ -t 1 ]] && echo "stdout=tty" || echo "stdout=notty"
echo "to-stderr" >&2
