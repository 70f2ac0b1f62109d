#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Who may use a cache DB file (issue 14.1, 14.3; server/README.md "One server per DB
# file"), with the real binaries: a caustics-render killed with SIGKILL mid-precompute
# leaves its job row running; a later render of another scene on the same DB finishes
# without running or waiting for it; caustics-cache jobs lists it as stale and
# jobs --drop --stale drops it. A server refuses a DB a live render uses, a render falls
# back (or fails with --require-server) on a DB a server holds, and --drop --stale is
# refused while a server holds the DB.
# usage: db_owner_test.sh CAUSTICS-RENDER CAUSTICS-SERVER CAUSTICS-CACHE MESH_DIR
set -u
render=$(realpath "$1") server=$(realpath "$2") cache=$(realpath "$3") meshes=$(realpath "$4")
tmp=$(mktemp -d "${TMPDIR:-/tmp}/caustics-db-owner-XXXXXX")
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
    rm -rf "$tmp"
}
trap cleanup EXIT
export XDG_CACHE_HOME=$tmp/xdg  # never the user's real cache
failures=0
pass() { echo "ok   - $1"; }
fail() { echo "FAIL - $1"; failures=$((failures + 1)); }
check() {  # check NAME COMMAND...: passes when the command succeeds
    local name=$1; shift
    if "$@"; then pass "$name"; else fail "$name"; fi
}

scene() {  # scene MESH RES: a specular MESH over a wall, one light, chain R
    cat <<EOF
{"format": "caustics-scene/1",
 "camera": {"eye": [0, 0, -4], "target": [0, 0, 3], "width": 16, "height": 12},
 "lights": [{"type": "point", "position": [0.3, -0.5, 1.5], "intensity": [10, 10, 10]}],
 "materials": {"mirror": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
               "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
 "objects": [{"mesh": "$meshes/$1", "material": "mirror"},
   {"quad": {"origin": [-6, -6, 3], "edge_u": [12, 0, 0], "edge_v": [0, 12, 0]},
    "material": "wall", "receiver": true}],
 "caustics": {"grid_resolution": $2, "alpha": 2.0, "sigma": 1e-4, "min_box": 1e-2,
              "tolerance": 0.5},
 "render": {"spp": 1, "seed": 3}}
EOF
}
scene plane7k.obj 256 >"$tmp/slow.json"  # a precompute of many seconds on one thread
scene plane_low.obj 32 >"$tmp/small.json"
cd "$tmp" || exit 1
db=$tmp/cache.db

# wait_running DB: waits until DB has a running job (a render is mid-precompute).
wait_running() {
    for _ in $(seq 1 1200); do
        "$cache" --db "$1" jobs 2>/dev/null | grep -q ' running ' && return 0
        sleep 0.05
    done
    return 1
}

# 1. A render killed with SIGKILL mid-precompute.
"$render" slow.json --out slow.exr --cache-db "$db" --threads 1 -q >slow.out 2>slow.err &
slow_pid=$!
pids+=("$slow_pid")
check "the slow render reaches its precompute" wait_running "$db"
# While it runs: a server on its DB is refused (the render holds a shared lock).
timeout 60 "$server" --listen 127.0.0.1:0 --db "$db" >busy.out 2>busy.err  # 124: it served
rc=$?
check "a server on a DB a live render uses: exit 1" test $rc -eq 1
check "... says the DB is in use" grep -q 'in use by another process' busy.err
"$cache" --db "$db" jobs >live.out 2>&1
check "jobs: a live owner is not called stale" grep -q 'in use by a live process' live.out
"$cache" --db "$db" jobs --drop --stale >live_drop.out 2>&1
rc=$?
check "jobs --drop --stale while a render runs: exit 1, nothing dropped" \
    bash -c "test $rc -eq 1 && grep -q 'may be live' live_drop.out && \
             '$cache' --db '$db' jobs | grep -q ' running '"
kill -9 "$slow_pid"; wait "$slow_pid" 2>/dev/null
key=$("$cache" --db "$db" jobs --json | sed -n 's/^ *"key": "\([0-9a-f]*\)",$/\1/p')
check "the killed render left one job row" test "${#key}" -eq 32

# 2. Another render on the same DB: its own table only, the stale job untouched.
"$render" small.json --out small.exr --cache-db "$db" --threads 2 >small.out 2>small.err
rc=$?
check "the next render succeeds" bash -c "test $rc -eq 0 && test -s small.exr"
check "... computing its own table in the embedded cache" \
    grep -q '0 cached, 1 computed' small.out
"$cache" --db "$db" jobs --json >after.json
check "... without running the killed render's job (still running, 1 attempt)" bash -c \
    "grep -A3 '\"key\": \"$key\"' after.json | tr -d ' \n' | \
     grep -q '\"state\":\"running\",\"attempts\":1,'"
check "... and no table for it" bash -c "! '$cache' --db '$db' show '$key' >/dev/null 2>&1"
check "jobs --json marks it stale" grep -q '"stale": true' after.json
"$cache" --db "$db" jobs >stale.out
check "jobs lists it, and says it is stale" bash -c \
    "grep -q '$key  running  attempts 1' stale.out && grep -q 'are stale' stale.out"
"$cache" --db "$db" jobs --drop --stale >drop.out 2>&1
check "jobs --drop --stale drops it" grep -q "dropped job $key" drop.out
check "... and nothing is left unfinished" bash -c \
    "'$cache' --db '$db' stats --json | grep -q '\"jobs_unfinished\": 0'"
"$cache" --db "$db" jobs --drop "${key:0:6}" >gone.out 2>&1
rc=$?
check "jobs --drop KEY of no job: exit 1" bash -c "test $rc -eq 1 && grep -q 'no job' gone.out"

# 3. A server holds the DB: renders fall back (or fail with --require-server), a second
#    server and --drop --stale are refused.
"$server" --listen 127.0.0.1:0 --port-file "$tmp/port" --db "$db" >server.log 2>&1 &
pids+=("$!")
for _ in $(seq 1 400); do [ -s "$tmp/port" ] && break; sleep 0.05; done
check "a server starts on the DB once no render uses it" test -s "$tmp/port"
timeout 60 "$server" --listen 127.0.0.1:0 --db "$db" >second.out 2>second.err
rc=$?
check "a second server on the same DB: exit 1, in use" bash -c \
    "test $rc -eq 1 && grep -q 'in use by another process' second.err"
check "... before serving or restarting anything" bash -c \
    "! grep -q -e listening -e restarted second.err"
"$render" small.json --out fb.exr --cache-db "$db" --threads 2 -q >fb.out 2>fb.err
rc=$?
check "a render on a server's DB falls back in-process" bash -c \
    "test $rc -eq 0 && grep -q 'in use by another process (a caustics-server' fb.err"
"$render" small.json --out rq.exr --cache-db "$db" --require-server -q >rq.out 2>rq.err
rc=$?
check "... or fails with --require-server" bash -c "test $rc -eq 1 && test ! -e rq.exr"
"$cache" --db "$db" jobs --drop --stale >srv_drop.out 2>&1
rc=$?
check "jobs --drop --stale while a server runs: exit 1" test $rc -eq 1

if [ $failures -ne 0 ]; then
    echo "$failures check(s) failed; outputs:"
    for f in *.out *.err *.json server.log; do echo "== $f"; cat "$f"; done
    exit 1
fi
echo "all checks passed"
