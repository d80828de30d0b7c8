# Sourced by the shell tests.
#   check NAME COMMAND...   runs COMMAND; counts a pass, or prints "FAIL: NAME" and counts a failure
#   expect_fail NAME STATUS REGEX COMMAND...
#                           runs COMMAND under `timeout 60`; passes only when it exits with exactly
#                           STATUS (so a crash, 134 or 139, or a hang, 124, never passes as a
#                           failure) and its stderr matches the extended regular expression REGEX
#   expect_help NAME TEXT COMMAND...
#                           runs COMMAND under `timeout 60`; passes only when it exits 0 and its
#                           standard output contains TEXT (a crash after printing the help fails)
#   json_field FILE KEY     the raw value of the first "KEY": scalar in FILE
#   json_number FILE KEY    the first "KEY": number in FILE
# A test ends with: echo "$pass passed, $failures failed"; test "$failures" -eq 0
failures=0
pass=0
check() {
  local name=$1; shift
  if "$@"; then pass=$((pass + 1)); else echo "FAIL: $name"; failures=$((failures + 1)); fi
}
expect_fail() {
  local name=$1 want=$2 regex=$3 err status=0; shift 3
  err=$(timeout 60 "$@" 2>&1 > /dev/null) || status=$?
  if [ "$status" -eq "$want" ] && grep -Eq -- "$regex" <<< "$err"; then
    pass=$((pass + 1))
  else
    echo "FAIL: $name (exit $status, expected $want and stderr matching '$regex'; stderr: ${err:0:300})"
    failures=$((failures + 1))
  fi
}
expect_help() {
  local name=$1 text=$2 out status=0; shift 2
  out=$(timeout 60 "$@" 2> /dev/null) || status=$?
  if [ "$status" -eq 0 ] && grep -qF -- "$text" <<< "$out"; then
    pass=$((pass + 1))
  else
    echo "FAIL: $name (exit $status, expected 0 and '$text' in the output)"
    failures=$((failures + 1))
  fi
}
json_field() { sed -n "s/.*\"$2\": *\([^,}]*\).*/\1/p" "$1" | head -n 1; }
json_number() { sed -n "s/.*\"$2\": *\([0-9.e+-]*\).*/\1/p" "$1" | head -n 1; }
