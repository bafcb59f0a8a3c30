# Assertions for the package tests (sourced): each failure is printed with what was expected and
# what came, and the test exits 1 at the end if any failed.
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
expect_eq() {  # WHAT EXPECTED ACTUAL
  [[ $2 == "$3" ]] || fail "$1: expected '$2', got '$3'"
}
expect_contains() {  # WHAT NEEDLE HAYSTACK
  [[ $3 == *"$2"* ]] || fail "$1: expected to contain '$2', got: ${3:0:2000}"
}
expect_status() {  # WHAT EXPECTED_STATUS COMMAND...: runs COMMAND, output in $out
  local what=$1 expected=$2 status=0
  shift 2
  out=$("$@" 2>&1) || status=$?
  [[ $status -eq $expected ]] || fail "$what: exit status $status, expected $expected: $* -> ${out:0:2000}"
}
finish() {
  if ((failures > 0)); then
    echo "$failures assertion(s) failed" >&2
    exit 1
  fi
  echo "all assertions passed"
}
