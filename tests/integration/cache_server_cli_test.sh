#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Integration test of caustics-cache --server HOST:PORT against a real caustics-server
# process on an ephemeral 127.0.0.1 port, checked against caustics-cache --db.
#
# usage: cache_server_cli_test.sh CAUSTICS_CACHE CACHE_FIXTURE CAUSTICS_SERVER SOURCE_DIR
#
# 1. caustics-cache-fixture stores the tables of three small scenes (examples/plane mesh;
#    the second scene's mesh moved, so it has its own hash, 40 days in the past; the
#    third's moved again, and its table evicted offline, so that its mesh is stored but
#    unused); one fresh table's blob is damaged with the sqlite3 shell. A copy (ref.db) is
#    the offline reference; the server runs on the original.
# 2. ls / show / stats / verify / evict --dry-run (human and --json) over the server
#    print what --db prints on ref.db (ages, the backend name and the DB file size
#    masked), the unused mesh and the producer included.
# 3. export --csv equals the offline export; the damaged table is reported unusable and
#    left in place; exporting counts nothing and leaves last_access (the old table,
#    exported, is still evicted by age below): listing and exporting change nothing.
# 4. Real evictions (--older-than, then KEY) print what the same evictions print offline
#    on a copy, and leave the server's DB equal to that copy (checked after SIGTERM).
# 5. A refused port, a silent listener (deadline) and a token-protected server: exit 1
#    with a clear message without the token or with a wrong or short one; --token-file
#    with the server's token works.
# Every check runs; the script exits 1 at the end if any failed.
set -uo pipefail

if [[ $# -ne 4 ]]; then
    echo "usage: $0 CAUSTICS_CACHE CACHE_FIXTURE CAUSTICS_SERVER SOURCE_DIR" >&2
    exit 2
fi
abs() { [[ $1 == /* ]] && echo "$1" || echo "$PWD/$1"; }
CACHE=$(abs "$1") FIXTURE=$(abs "$2") SERVER=$(abs "$3") SOURCE_DIR=$(abs "$4")
MESH=$SOURCE_DIR/examples/plane/meshes/plane1k.obj
for tool in "$CACHE" "$FIXTURE" "$SERVER"; do
    [[ -x $tool ]] || { echo "FAIL: $tool is not executable" >&2; exit 1; }
done
for need in sqlite3 python3; do
    command -v $need >/dev/null || { echo "FAIL: $need is needed" >&2; exit 1; }
done
WORK=$(mktemp -d "${TMPDIR:-/tmp}/cache_server_cli.XXXXXX")
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done
    rm -rf "$WORK"
}
trap cleanup EXIT
cd "$WORK" || exit 1
failures=0 checks=0
pass() { checks=$((checks + 1)); }
fail() { checks=$((checks + 1)); failures=$((failures + 1)); echo "FAIL: $*" >&2; }

# run NAME EXPECTED_EXIT ARGS...: caustics-cache, output in NAME.out / NAME.err.
run() {
    local name=$1 expected=$2 rc=0
    shift 2
    "$CACHE" "$@" >"$name.out" 2>"$name.err" || rc=$?
    if [[ $rc -eq $expected ]]; then pass; else
        fail "$name: exit $rc, expected $expected ($*): $(head -c 400 "$name.err")"
    fi
}
expect_in() { if grep -qF -- "$3" "$2"; then pass; else fail "$1: '$3' not in $2: $(head -c 600 "$2")"; fi; }
# Masks what legitimately differs: ages, the backend name, the DB file size (the server
# writes its counters into its file), and the store's own warnings (printed offline
# only: there the store runs in-process).
normalize() {
    sed -E -e 's/[0-9]+[smhdw] ago/N ago/g' -e 's/ +[0-9]+[smhdw]$/ AGE/' \
        -e 's/\((server|db) .*\)$/(BACKEND)/' -e 's/^Statistics \(.*\):$/Statistics:/' \
        -e 's/^(  file +)[^,]*,/\1SIZE,/' -e '/^caustics: warning: /d' "$1"
}
# same NAME SERVER_OUT OFFLINE_OUT: equal after normalize.
same() {
    if diff <(normalize "$2") <(normalize "$3") >"$1.diff"; then pass; else
        fail "$1: --server and --db outputs differ: $(head -c 1200 "$1.diff")"
    fi
}
# both NAME EXIT ARGS...: the command over the server (NAME.out) and on ref.db
# (NAME_db.out) with the expected exit, and the same output.
both() {
    local name=$1 expected=$2
    shift 2
    run "$name" "$expected" --server "$ADDR" "$@"
    run "${name}_db" "$expected" --db "$REF" "$@"
    if [[ $name == *_json ]]; then
        same_json "$name"
    else
        same "$name" "$name.out" "${name}_db.out"
    fi
    same "$name.err" "$name.err" "${name}_db.err"
}
cat >compare.py <<'EOF'
# compare.py SERVER.json OFFLINE.json: equal, except the DB file size (the server writes
# its counters into its file) and age_seconds (another "now"); compute_seconds within
# 1e-9 (sent as milliseconds).
import json, sys
IGNORED = {"age_seconds", "file_bytes"}
def diff(a, b, path):
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if k in IGNORED:
                continue
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only on one side")
            else:
                out += diff(a[k], b[k], f"{path}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} vs {len(b)} items"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in diff(x, y, f"{path}[{i}]")]
    if isinstance(a, float) or isinstance(b, float):
        return [] if abs(a - b) <= 1e-9 * max(1.0, abs(b)) else [f"{path}: {a} vs {b}"]
    return [] if a == b else [f"{path}: {a!r} vs {b!r}"]
problems = diff(json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), "$")
print("\n".join(problems))
sys.exit(1 if problems else 0)
EOF
# same_json NAME: NAME.out (server) and NAME_db.out (offline) agree (compare.py).
same_json() {
    if python3 compare.py "$1.out" "$1_db.out" >"$1.diff" 2>&1; then pass; else
        fail "$1: JSON differs: $(head -c 1200 "$1.diff")"
    fi
}
json_check() {
    if python3 -c "import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if ($3) else 1)" \
        "$2" 2>/dev/null; then pass; else fail "$1: JSON check '$3' failed on $2"; fi
}
# start_server NAME ARGS...: starts caustics-server on 127.0.0.1:0, sets PORT.
start_server() {
    local name=$1
    shift
    rm -f "$name.port"
    "$SERVER" --listen 127.0.0.1:0 --port-file "$name.port" --threads 2 "$@" 2>"$name.log" &
    SERVER_PID=$!
    pids+=("$SERVER_PID")
    for _ in $(seq 1 500); do [[ -s $name.port ]] && break; sleep 0.02; done
    PORT=$(cat "$name.port" 2>/dev/null)
    [[ -n $PORT ]] || { echo "FAIL: $name did not start: $(cat "$name.log")" >&2; exit 1; }
}
stop_server() {
    kill -TERM "$SERVER_PID"
    wait "$SERVER_PID"
    local rc=$?
    [[ $rc -eq 0 ]] && pass || fail "server exit $rc on SIGTERM: $(tail -3 "$1.log")"
}

# ---- fixture -------------------------------------------------------------------------
write_scene() {  # write_scene OUT LIGHTS_JSON MESH_TRANSLATE
    cat >"$1" <<EOF
{"format": "caustics-scene/1", "lights": $2,
 "materials": {
   "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
   "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
 "objects": [
   {"mesh": "$MESH", "material": "gold", "transform": {"translate": $3}},
   {"quad": {"origin": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
    "material": "floor", "receiver": true}],
 "caustics": {"grid_resolution": 32, "alpha": 4.0, "sigma": 1e-3, "min_box": 1e-3}}
EOF
}
write_scene fresh.json '[{"type": "point", "position": [3, 1, 4], "intensity": [50, 50, 50]},
                         {"type": "point", "position": [-2, 3, 3], "intensity": [9, 9, 9]}]' \
    '[0, 0, 0]'
write_scene old.json '[{"type": "point", "position": [1, 4, 2], "intensity": [50, 50, 50]}]' \
    '[0, 0.25, 0]'
write_scene spare.json '[{"type": "point", "position": [1, 4, 2], "intensity": [50, 50, 50]}]' \
    '[0, 0.5, 0]'
DB=$WORK/server.db
"$FIXTURE" fresh.json "$DB" >fixture_fresh.txt || { echo "FAIL: fixture (fresh)" >&2; exit 1; }
"$FIXTURE" old.json "$DB" --age-days 40 >fixture_old.txt || { echo "FAIL: fixture (old)" >&2; exit 1; }
"$FIXTURE" spare.json "$DB" >fixture_spare.txt || { echo "FAIL: fixture (spare)" >&2; exit 1; }
mapfile -t FRESH < <(awk '/^stored/ {print $2}' fixture_fresh.txt)
OLD=$(awk '/^stored/ {print $2}' fixture_old.txt)
SPARE=$(awk '/^stored/ {print $2}' fixture_spare.txt)
[[ ${#FRESH[@]} -eq 2 && -n $OLD && -n $SPARE ]] ||
    { echo "FAIL: the fixture stored ${#FRESH[@]}+1+1 tables" >&2; exit 1; }
# The spare table goes (offline), its mesh stays: stored, and used by no table.
"$CACHE" --db "$DB" evict "$SPARE" >spare_evict.txt ||
    { echo "FAIL: offline evict of the spare table" >&2; exit 1; }
K0=${FRESH[0]} BAD=${FRESH[1]}
K0_PAYLOAD=$(awk -v k="$K0" '$2 == k {print $11}' fixture_fresh.txt)
sqlite3 "$DB" "UPDATE payloads SET data = substr(data, 1, 99) ||
  CASE WHEN substr(data, 100, 1) = X'5A' THEN X'A5' ELSE X'5A' END || substr(data, 101)
  WHERE key = X'$BAD'"
REF=$WORK/ref.db
cp "$DB" "$REF"
REF_SUM=$(sha256sum "$REF" | cut -d' ' -f1)  # the offline reference never changes

start_server main --db "$DB"
ADDR=127.0.0.1:$PORT
echo "INFO: caustics-server on $ADDR (fresh $K0, damaged $BAD, old $OLD)"

# ---- read-only commands: the same answers as offline ---------------------------------
both ls 0 ls
expect_in ls ls.out "3 tables, 3 meshes"
expect_in ls ls.out "(server $ADDR)"
grep -E "^mesh [0-9a-f]{32}  1194 triangles, .*, stored [0-9]+[smhdw] ago, 0 tables\$" ls.out \
    >/dev/null && pass || fail "ls: the unused mesh's line is missing: $(cat ls.out)"
grep -E "^  $OLD  R +0 +0 +32 +[0-9]+ .* +40d\$" ls.out >/dev/null && pass ||
    fail "ls: the old table's line (light 0, res 32, age 40d) is missing: $(cat ls.out)"
both ls_json 0 ls --json
json_check ls_json ls_json.out "all(m['stored'] and m['triangles'] > 0 for m in j['meshes'])"
json_check ls_json ls_json.out "sorted(len(m['tables']) for m in j['meshes']) == [0, 1, 2]"
both show 0 show "$K0"
expect_in show show.out "producer        caustics-cache-fixture"
both show_prefix 0 show "${K0:0:8}"
both show_json 0 show "$K0" --json
both show_unknown 1 show 0123456789abcdef0123456789abcdef
expect_in show_unknown show_unknown.err "caustics-cache: error: no table"
both stats 0 stats
expect_in stats stats.out ", schema version 1"
grep -E "^  file +[1-9][0-9.]* [KMG]?i?B, schema" stats.out >/dev/null && pass ||
    fail "stats: the server's DB file size is missing: $(cat stats.out)"
both stats_json 0 stats --json
json_check stats_json stats_json.out \
    "j['store']['tables'] == 3 and j['store']['meshes'] == 3 and j['counters']['table_computed'] == 4"
json_check stats_json stats_json.out \
    "j['store']['file_bytes'] > 0 and j['store']['schema_version'] == 1 and j['store']['table_entries'] > 0"
both verify 1 verify
expect_in verify verify.out "BAD   $BAD  checksum_mismatch"
expect_in verify verify.out "3 tables verified: 2 ok, 1 bad"
both verify_one 0 verify "$K0"
both verify_bad 1 verify "$BAD"
both verify_json 1 verify --json
both evict_dry_key 0 evict "$K0" --dry-run
expect_in evict_dry_key evict_dry_key.out "would evict table $K0"
both evict_dry_age 0 evict --older-than 30d --dry-run
expect_in evict_dry_age evict_dry_age.out "would evict 1 table and 1 mesh"
both evict_dry_json 0 evict --older-than 4w --dry-run --json

# ---- export --------------------------------------------------------------------------
run export 0 --server "$ADDR" export "$K0" --csv server.csv
run export_db 0 --db "$REF" export "$K0" --csv offline.csv
cmp -s server.csv offline.csv && pass || fail "export: the CSV files differ"
expect_in export export.out "wrote $(($(wc -l <offline.csv) - 1)) entries of table $K0"
# The old table too: an export is no use, so evict --older-than 30d still takes it below.
run export_old 0 --server "$ADDR" export "${OLD:0:8}" --csv server_old.csv
run export_old_db 0 --db "$REF" export "${OLD:0:8}" --csv offline_old.csv
cmp -s server_old.csv offline_old.csv && pass || fail "export_old: the CSV files differ"
both export_bad 1 export "$BAD" --csv bad.csv
expect_in export_bad export_bad.err "no usable table $BAD"
[[ ! -e bad.csv ]] && pass || fail "export_bad: left a CSV behind"
# Nothing above evicted, counted or touched anything (exports are inspection reads).
run stats_served 0 --server "$ADDR" stats --json
c="j['counters']"
json_check stats_served stats_served.out \
    "$c['bytes_served'] == 0 and $c['tables_served'] == 0 and $c['table_hit'] == 0"
json_check stats_served stats_served.out \
    "$c['store_corrupt_entry'] == 0 and $c['table_evicted'] == 1 and j['store']['tables'] == 3"
run show_old_after 0 --server "$ADDR" show "$OLD" --json
run show_old_db 0 --db "$REF" show "$OLD" --json
json_check show_old_after show_old_after.out \
    "j['last_access'] == json.load(open('show_old_db.out'))['last_access']"

# ---- real evictions, mirrored offline on a copy --------------------------------------
[[ $(sha256sum "$REF" | cut -d' ' -f1) == "$REF_SUM" ]] && pass || fail "ref.db changed"
cp "$REF" mirror.db
run evict_age 0 --server "$ADDR" evict --older-than 30d
run evict_age_db 0 --db mirror.db evict --older-than 30d
same evict_age evict_age.out evict_age_db.out
expect_in evict_age evict_age.out "evicted 1 table and 1 mesh"
run evict_key 0 --server "$ADDR" evict "${BAD:0:10}"
run evict_key_db 0 --db mirror.db evict "${BAD:0:10}"
same evict_key evict_key.out evict_key_db.out
run evict_again 1 --server "$ADDR" evict "$BAD"
expect_in evict_again evict_again.err "no table"
run ls_after 0 --server "$ADDR" ls
run verify_after 0 --server "$ADDR" verify
expect_in verify_after verify_after.out "1 table verified: 1 ok, 0 bad"
stop_server main
run ls_after_db 0 --db "$DB" ls
same ls_after ls_after.out ls_after_db.out
run ls_mirror 0 --db mirror.db ls
same ls_mirror ls_after_db.out ls_mirror.out
run stats_after_db 0 --db "$DB" stats --json
json_check stats_after_db stats_after_db.out \
    "$c['table_evicted'] == 3 and $c['mesh_evicted'] == 1 and j['store']['tables'] == 1"

# ---- unreachable servers -------------------------------------------------------------
ms() { echo $(($(date +%s%N) / 1000000)); }
t0=$(ms)
run refused 1 --server "$ADDR" ls
echo "INFO: refused port: exit after $(($(ms) - t0)) ms"
expect_in refused refused.err "caustics-cache: error: cannot connect to server $ADDR"
python3 -c 'import socket, sys, time
s = socket.socket(); s.bind(("127.0.0.1", 0)); s.listen(8)
open(sys.argv[1], "w").write(str(s.getsockname()[1])); time.sleep(120)' silent.port &
silent_pid=$!
pids+=("$silent_pid")
for _ in $(seq 1 500); do [[ -s silent.port ]] && break; sleep 0.02; done
t0=$(ms)
run silent 1 --server "127.0.0.1:$(cat silent.port)" stats
echo "INFO: silent listener: exit after $(($(ms) - t0)) ms (connect deadline 5000 ms)"
expect_in silent silent.err "cannot connect to server 127.0.0.1:$(cat silent.port) within 5000 ms"
kill "$silent_pid" && wait "$silent_pid" 2>/dev/null
printf 'a-token-of-at-least-16-chars\n' >token
printf '  another-token-16-chars-long \n' >wrong_token
printf 'short\n' >short_token
start_server token --db "$WORK/token.db" --token-file token
run token 1 --server "127.0.0.1:$PORT" ls
expect_in token token.err "UNAUTHENTICATED"
run token_wrong 1 --server "127.0.0.1:$PORT" --token-file wrong_token ls
expect_in token_wrong token_wrong.err "UNAUTHENTICATED"
run token_short 1 --server "127.0.0.1:$PORT" --token-file short_token ls
expect_in token_short token_short.err "short_token: the token must be at least 16 characters"
run token_missing 1 --server "127.0.0.1:$PORT" --token-file no_such_file ls
expect_in token_missing token_missing.err "no_such_file: cannot read the token file"
run token_db 2 --db "$REF" --token-file token ls
expect_in token_db token_db.err "--token-file only applies to --server"
run token_ok 0 --server "127.0.0.1:$PORT" --token-file token stats --json
json_check token_ok token_ok.out "j['store']['tables'] == 0 and j['store']['schema_version'] == 1"
stop_server token

echo "cache_server_cli: $checks checks, $failures failed"
[[ $failures -eq 0 ]]
