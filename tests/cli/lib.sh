# Shared by the CLI test scripts (source it first): the binary under test, a scratch folder
# removed on exit, pass/fail counts, and the check every bad input must pass.
TACTEX=${TACTEX:?set TACTEX to the tactex binary}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
passed=0
failed=0

pass() { passed=$((passed + 1)); }
fail() { failed=$((failed + 1)); echo "FAIL: $*"; }

# expect_error "what" "stderr substring" -- args...: tactex exits 2 (docs/errors.md) with
# exactly one line on stderr, holding the substring.
expect_error() {
  local what=$1 needle=$2
  shift 3
  "$TACTEX" "$@" >"$work/out" 2>"$work/err"
  local code=$?
  local lines
  lines=$(wc -l <"$work/err")
  if [ "$code" -ne 2 ]; then fail "$what: exit $code, expected 2: $(cat "$work/err")"; return; fi
  if [ "$lines" -ne 1 ]; then fail "$what: $lines lines on stderr: $(cat "$work/err")"; return; fi
  if ! grep -qF -- "$needle" "$work/err"; then fail "$what: stderr lacks '$needle': $(cat "$work/err")"; return; fi
  pass
}
