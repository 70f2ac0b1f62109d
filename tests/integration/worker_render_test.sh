#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# caustics-render's table acquisition end to end, with the real binaries: the embedded
# cache (default location under $XDG_CACHE_HOME, and --cache-db), then a caustics-server
# process on an ephemeral 127.0.0.1 port: first render computes, a re-render with another
# camera and spp is a hit (the server's counters, read with caustics-cache --db), and once
# the server is gone: fallback to in-process computation, or --require-server failing;
# last a server with --token-file: --token-file with its token works, none is refused.
# usage: worker_render_test.sh CAUSTICS-RENDER CAUSTICS-SERVER CAUSTICS-CACHE MESH_DIR
set -u
render=$(realpath "$1") server=$(realpath "$2") cache=$(realpath "$3") meshes=$(realpath "$4")
tmp=$(mktemp -d "${TMPDIR:-/tmp}/caustics-worker-render-XXXXXX")
server_pid=""
cleanup() {
    [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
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
counter() {  # counter DB NAME: prints the server counter NAME of DB
    "$cache" --db "$1" stats --json | sed -n "s/^ *\"$2\": \([0-9]*\),\{0,1\}$/\1/p"
}

scene() {  # scene EYE_X SPP: a mirror over a wall, one light, chain R
    cat <<EOF
{"format": "caustics-scene/1",
 "camera": {"eye": [$1, 0, -4], "target": [0, 0, 3], "width": 40, "height": 30},
 "lights": [{"type": "point", "position": [0.3, -0.5, 1.5], "intensity": [10, 10, 10]}],
 "materials": {"mirror": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
               "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
 "objects": [{"mesh": "$meshes/plane_low.obj", "material": "mirror"},
   {"quad": {"origin": [-6, -6, 3], "edge_u": [12, 0, 0], "edge_v": [0, 12, 0]},
    "material": "wall", "receiver": true}],
 "caustics": {"grid_resolution": 64, "alpha": 2.0, "sigma": 1e-4, "min_box": 1e-2,
              "tolerance": 0.5},
 "render": {"spp": $2, "seed": 3}}
EOF
}
scene 0 2 >"$tmp/a.json"
scene 1.5 8 >"$tmp/b.json"  # another camera and spp: the same table
cd "$tmp" || exit 1

# 1. Embedded, default DB location: cold, then warm.
"$render" a.json --out e1.exr --threads 2 >e1.out 2>e1.err
check "embedded first render succeeds" test -s e1.exr
check "embedded first render computes" grep -q '0 cached, 1 computed, 1 meshes uploaded.*cold start' e1.out
check "embedded DB under \$XDG_CACHE_HOME/caustics" test -s "$XDG_CACHE_HOME/caustics/cache.db"
"$render" b.json --out e2.exr --threads 2 >e2.out 2>e2.err
check "embedded re-render is warm" grep -q '1 cached, 0 computed, 0 meshes uploaded.*warm start' e2.out
check "embedded counters: 1 hit, 1 miss, 1 computed" test \
    "$(counter "$XDG_CACHE_HOME/caustics/cache.db" table_hit)/$(counter "$XDG_CACHE_HOME/caustics/cache.db" table_miss)/$(counter "$XDG_CACHE_HOME/caustics/cache.db" table_computed)" = 1/1/1
"$render" a.json --out e3.exr --cache-db "$tmp/own/cache.db" -q >e3.out 2>e3.err
check "--cache-db creates its own DB" test -s "$tmp/own/cache.db"

# 1b. The table is stored while the render runs (issue 16); a store that fails (here a
#     trigger refuses the payload insert) leaves the image, a warning and no half table.
command -v sqlite3 >/dev/null || fail "the sqlite3 shell is needed for section 1b"
"$render" a.json --out s0.exr --cache-db "$tmp/refuse.db" --threads 2 -q >s0.out 2>s0.err
sqlite3 refuse.db "DELETE FROM table_meshes; DELETE FROM payloads; DELETE FROM tables;
    CREATE TRIGGER refuse BEFORE
    INSERT ON payloads BEGIN SELECT RAISE(ABORT, 'test refuses payloads'); END;"
"$render" a.json --out s1.exr --cache-db "$tmp/refuse.db" --threads 2 >s1.out 2>s1.err
rc=$?
check "failed store: exit 0" test $rc -eq 0
check "failed store: image written" test -s s1.exr
check "failed store: the table was computed" grep -q '0 cached, 1 computed' s1.out
check "failed store: a warning names the failure" \
    grep -q 'warning: table .*storing the table failed.*test refuses payloads.*not cached' s1.err
check "failed store: no table row left" \
    test "$(sqlite3 refuse.db 'SELECT count(*) FROM tables')" = 0
sqlite3 refuse.db "DROP TRIGGER refuse"
"$render" a.json --out s2.exr --cache-db "$tmp/refuse.db" --threads 2 >s2.out 2>s2.err
check "after a failed store the next render computes and stores" \
    bash -c "grep -q '0 cached, 1 computed' s2.out && ! grep -q warning s2.err"
"$render" b.json --out s3.exr --cache-db "$tmp/refuse.db" --threads 2 >s3.out 2>s3.err
check "then the table is fetched from the DB" grep -q '1 cached, 0 computed.*warm start' s3.out

# 2. A caustics-server process on an ephemeral loopback port.
"$server" --listen 127.0.0.1:0 --port-file "$tmp/port" --db "$tmp/server.db" --threads 2 \
    >server.log 2>&1 &
server_pid=$!
for _ in $(seq 1 200); do [ -s "$tmp/port" ] && break; sleep 0.05; done
port=$(cat "$tmp/port" 2>/dev/null)
check "server started" test -n "$port"
"$render" a.json --out r1.exr --server "127.0.0.1:$port" --threads 2 >r1.out 2>r1.err
check "remote first render succeeds" test -s r1.exr
check "remote first render computes on the server" \
    grep -q "server 127.0.0.1:$port: 0 cached, 1 computed, 1 meshes uploaded.*cold start" r1.out
check "no fallback warning when the server works" bash -c '! grep -q warning r1.err'
"$render" b.json --out r2.exr --server "127.0.0.1:$port" --threads 2 >r2.out 2>r2.err
check "remote re-render (other camera, spp) is a hit" \
    grep -q '1 cached, 0 computed, 0 meshes uploaded.*warm start' r2.out
check "server counters: 1 hit, 1 miss, 1 computed, 1 mesh" test \
    "$(counter server.db table_hit)/$(counter server.db table_miss)/$(counter server.db table_computed)/$(counter server.db mesh_stored)" = 1/1/1/1

# 3. The server goes away: fallback (still a correct render), or fail fast.
kill -TERM "$server_pid"; wait "$server_pid"; server_pid=""
"$render" a.json --out f1.exr --server "127.0.0.1:$port" --threads 2 -q >f1.out 2>f1.err
rc=$?
check "without the server: exit 0" test $rc -eq 0
check "without the server: image written" test -s f1.exr
check "without the server: says it falls back" grep -q 'computing them in-process instead' f1.err
check "without the server: names the failure" grep -q "cannot connect to server 127.0.0.1:$port" f1.err
"$render" a.json --out f2.exr --server "127.0.0.1:$port" --require-server -q >f2.out 2>f2.err
rc=$?
check "--require-server without the server: exit 1" test $rc -eq 1
check "--require-server: clear message" grep -q "error: cannot connect to server 127.0.0.1:$port.*--require-server" f2.err
check "--require-server: no output file" test ! -e f2.exr

# 4. A token-protected server: the same token file on both sides.
printf 'a-token-of-at-least-16-chars\n' >token
printf 'short\n' >short_token
"$server" --listen 127.0.0.1:0 --port-file "$tmp/tport" --db "$tmp/token.db" --threads 2 \
    --token-file token >token_server.log 2>&1 &
server_pid=$!
for _ in $(seq 1 200); do [ -s "$tmp/tport" ] && break; sleep 0.05; done
tport=$(cat "$tmp/tport" 2>/dev/null)
check "token server started" test -n "$tport"
"$render" a.json --out t1.exr --server "127.0.0.1:$tport" --token-file token --threads 2 \
    --require-server >t1.out 2>t1.err
check "--token-file: the render computes on the server" \
    grep -q "server 127.0.0.1:$tport: 0 cached, 1 computed, 1 meshes uploaded" t1.out
"$render" a.json --out t2.exr --server "127.0.0.1:$tport" --require-server -q >t2.out 2>t2.err
rc=$?
check "no token: exit 1, UNAUTHENTICATED" bash -c "test $rc -eq 1 && grep -q UNAUTHENTICATED t2.err"
"$render" a.json --out t3.exr --server "127.0.0.1:$tport" --token-file short_token -q \
    >t3.out 2>t3.err
rc=$?
check "short token file: exit 1, says why, no output" bash -c \
    "test $rc -eq 1 && grep -q 'short_token: the token must be at least 16 characters' t3.err && test ! -e t3.exr"
"$render" a.json --out t4.exr --token-file token -q >t4.out 2>t4.err
rc=$?
check "--token-file without --server: usage error" bash -c \
    "test $rc -eq 2 && grep -q -- '--token-file only applies to --server' t4.err"
kill -TERM "$server_pid"; wait "$server_pid"; server_pid=""
check "token server counters: 1 miss, 1 computed" test \
    "$(counter token.db table_miss)/$(counter token.db table_computed)" = 1/1

if [ $failures -ne 0 ]; then
    echo "$failures check(s) failed; outputs:"
    for f in *.out *.err server.log token_server.log; do echo "== $f"; cat "$f"; done
    exit 1
fi
echo "all checks passed"
