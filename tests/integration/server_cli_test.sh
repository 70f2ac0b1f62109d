#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Command-line test of caustics-server: --help and --version, usage errors (exit 1 with a
# "caustics-server:" message), the listen policy (no 0.0.0.0 without --allow-remote and a
# token file), --listen HOST:PORT checks, an unwritable --port-file, the warning for a
# world-readable token file, a start on an ephemeral loopback port, a second server on
# its port or its DB refused, and a clean SIGTERM shutdown.
#
# usage: server_cli_test.sh CAUSTICS_SERVER
# Every check runs; the script exits 1 at the end if any failed.
set -uo pipefail

if [[ $# -ne 1 ]]; then
    echo "usage: $0 CAUSTICS_SERVER" >&2
    exit 2
fi
SERVER=$1
[[ -x $SERVER ]] || { echo "FAIL: $SERVER is not executable" >&2; exit 1; }
WORK=$(mktemp -d "${TMPDIR:-/tmp}/server_cli.XXXXXX")
pid=""
cleanup() { [[ -n $pid ]] && kill -9 "$pid" 2>/dev/null; rm -rf "$WORK"; }
trap cleanup EXIT
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }

export XDG_CACHE_HOME=$WORK/xdg HOME=$WORK  # never the user's default cache DB

# expect_error NAME PATTERN ARGS...: exit 1, stderr matches PATTERN. A server that starts
# instead of refusing is stopped after 60 s (exit 124 then: a failed check, not a hang).
expect_error() {
    local name=$1 pattern=$2
    shift 2
    timeout 60 "$SERVER" "$@" >"$WORK/out" 2>"$WORK/err"
    local rc=$?
    [[ $rc -eq 1 ]] || fail "$name: exit $rc, expected 1"
    grep -q -- "$pattern" "$WORK/err" || fail "$name: stderr lacks '$pattern': $(cat "$WORK/err")"
}

"$SERVER" --help >"$WORK/help" || fail "--help exited non-zero"
for word in --listen --db --threads --max-mesh-bytes --max-message-bytes --max-jobs \
            --token-file --allow-remote "Common options" "Limits"; do
    grep -q -- "$word" "$WORK/help" || fail "--help does not mention $word"
done
"$SERVER" --version | grep -q '^caustics-server [0-9]' || fail "--version"

expect_error "unknown option" "unknown option '--bogus'" --bogus
expect_error "missing value" "--db: missing value" --db
expect_error "bad number" "--threads: expected an integer" --threads many
expect_error "bad size" "--max-mesh-bytes: expected a size" --max-mesh-bytes 12X
# One --threads rule in the three tools: 1..4096, no flag = all cores.
expect_error "--threads 0" "--threads: expected an integer in \[1, 4096\]" --threads 0 \
    --listen 127.0.0.1:0 --db "$WORK/t.db"
# --listen is HOST:PORT (common/util/host_port.h): no default port, ports up to 65535.
expect_error "port out of range" "port 99999 is not in \[0, 65535\]" --listen 127.0.0.1:99999 \
    --db "$WORK/t.db"
expect_error "missing port" "missing the :PORT" --listen 127.0.0.1 --db "$WORK/t.db"
expect_error "not an address" "'bogus' is not HOST:PORT" --listen bogus --db "$WORK/t.db"
expect_error "IPv6 without brackets" "goes in brackets" --listen ::1:50051 --db "$WORK/t.db"
expect_error "bad host" "is not a host name" --listen 'a b:1' --db "$WORK/t.db"
expect_error "unwritable --port-file" "--port-file $WORK/no/such/dir/port: cannot write" \
    --listen 127.0.0.1:0 --db "$WORK/pf.db" --port-file "$WORK/no/such/dir/port"
grep -q "listening" "$WORK/err" && fail "unwritable --port-file: the server started listening"
expect_error "0.0.0.0 refused" "not a loopback address" --listen 0.0.0.0:50051 --db "$WORK/a.db"
expect_error "LAN address refused" "not a loopback address" --listen 192.168.1.2:1 --db "$WORK/a.db"
expect_error "remote needs a token" "needs --token-file" --listen 0.0.0.0:50051 --allow-remote \
    --db "$WORK/a.db"
printf 'short\n' >"$WORK/short.token"
expect_error "short token" "at least 16 characters" --token-file "$WORK/short.token" \
    --db "$WORK/a.db"
expect_error "missing token file" "cannot read the token file" --token-file "$WORK/none" \
    --db "$WORK/a.db"
mkdir -p "$WORK/not-a-db"
expect_error "unopenable db" "caustics-server: error:" --listen 127.0.0.1:0 --db "$WORK/not-a-db"
[[ ! -e $WORK/a.db ]] || fail "a refused start created the DB"

# A real start on an ephemeral port, then SIGTERM.
printf 'a-token-of-at-least-16-chars\n' >"$WORK/good.token"
chmod 600 "$WORK/good.token"
# A token file every user may read: a warning at start (the server still starts).
cp "$WORK/good.token" "$WORK/open.token"
chmod 644 "$WORK/open.token"
"$SERVER" --listen 127.0.0.1:0 --db "$WORK/warn.db" --port-file "$WORK/wport" \
    --token-file "$WORK/open.token" 2>"$WORK/wlog" &
wpid=$!
for _ in $(seq 1 500); do [[ -s $WORK/wport ]] && break; sleep 0.02; done
kill -TERM "$wpid"; wait "$wpid"
grep -q "open.token: every user of this machine may read the shared secret" "$WORK/wlog" ||
    fail "no warning for a world-readable token file: $(cat "$WORK/wlog")"
"$SERVER" --listen 127.0.0.1:0 --db "$WORK/cache.db" --port-file "$WORK/port" \
    --token-file "$WORK/good.token" 2>"$WORK/log" &
pid=$!
for _ in $(seq 1 500); do [[ -s $WORK/port ]] && break; sleep 0.02; done
if [[ -s $WORK/port ]]; then
    port=$(cat "$WORK/port")
    [[ $port =~ ^[0-9]+$ && $port -gt 0 ]] || fail "port file holds '$port'"
    grep -q "listening on 127.0.0.1:0 (port $port)" "$WORK/log" || fail "no listening line"
    grep -q "token required" "$WORK/log" || fail "the log does not say a token is required"
    [[ -e $WORK/cache.db ]] || fail "no DB file created"
else
    fail "the server did not write its port: $(cat "$WORK/log")"
fi
grep -q "every user of this machine may read" "$WORK/log" &&
    fail "a warning for a token file only its owner reads"

# While it runs: a second server on its port, or on its DB, is refused (exit 1).
if [[ -n ${port:-} ]]; then
    expect_error "second server on a port in use" "address in use" \
        --listen "127.0.0.1:$port" --db "$WORK/other.db"
    grep -q "listening" "$WORK/err" && fail "the second server on port $port says listening"
    expect_error "second server on a DB in use" "in use by another process" \
        --listen 127.0.0.1:0 --db "$WORK/cache.db"
    grep -q "listening" "$WORK/err" && fail "the second server on the DB says listening"
fi
kill -TERM "$pid"
wait "$pid"
rc=$?
pid=""
[[ $rc -eq 0 ]] || fail "SIGTERM exit $rc"
grep -q "shutdown clean" "$WORK/log" || fail "no 'shutdown clean' line: $(cat "$WORK/log")"

if [[ $failures -gt 0 ]]; then
    echo "server_cli: $failures check(s) failed" >&2
    exit 1
fi
echo "server_cli: all checks passed"
