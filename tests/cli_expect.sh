# Sourced by the CLI test scripts: a scratch directory, a failure count, `fail`, `expect`,
# `expect_error` and `finish`.
set -u
failures=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# expect STATUS PATTERN -- command...: the command exits with STATUS and its output matches.
expect() {
  local status=$1 pattern=$2
  shift 3
  local out
  out=$("$@" 2>&1)
  local got=$?
  if [ "$got" -ne "$status" ] || ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL: $* -> status $got (want $status), output:"
    echo "$out" | head -20
    failures=$((failures + 1))
  else
    echo "ok: $*"
  fi
}

fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect_error STATUS PATTERN -- command...: exits with STATUS, stderr matches, stdout empty.
expect_error() {
  local status=$1 pattern=$2
  shift 3
  "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" -ne "$status" ] || ! grep -qE -- "$pattern" "$tmp/err" || [ -s "$tmp/out" ]; then
    fail "$* -> status $got (want $status); stdout: $(head -c 200 "$tmp/out"); stderr: $(head -c 300 "$tmp/err")"
  else
    echo "ok: $*"
  fi
}

# finish NAME: the script's last line; reports the count and fails the test on any failure.
finish() {
  echo "$1: $failures failed"
  [ "$failures" -eq 0 ]
}
