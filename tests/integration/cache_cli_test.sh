#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Integration test of caustics-cache --db (CONTRACT.md) on a real store file.
#
# usage: cache_cli_test.sh CAUSTICS_CACHE CACHE_FIXTURE CAUSTICS_BOUNDS PROJECT_SOURCE_DIR
#
# 1. caustics-cache-fixture computes the tables of two small scenes (examples/plane mesh)
#    and stores them with their mesh in one DB, the second scene 40 days in the past.
# 2. ls / show / stats / verify / export (human and --json) are checked against what
#    the fixture stored; export must equal caustics-bounds' CSV rows of the same table.
#    None of these (nor evict --dry-run) may change the DB file.
# 3. A blob damaged with the sqlite3 shell fails verify and export; evict removes it.
# 4. evict --older-than (dry run, then real) removes exactly the old table; evict KEY.
# 5. Usage errors exit 2 with "caustics-cache: <msg>"; runtime errors exit 1.
# Every check runs; the script exits 1 at the end if any failed.
set -euo pipefail

if [[ $# -ne 4 ]]; then
    echo "usage: $0 CAUSTICS_CACHE CACHE_FIXTURE CAUSTICS_BOUNDS PROJECT_SOURCE_DIR" >&2
    exit 2
fi
abs() { [[ $1 == /* ]] && echo "$1" || echo "$PWD/$1"; }
CACHE=$(abs "$1")
FIXTURE=$(abs "$2")
BOUNDS=$(abs "$3")
SOURCE_DIR=$(abs "$4")
MESH=$SOURCE_DIR/examples/plane/meshes/plane1k.obj
for tool in "$CACHE" "$FIXTURE" "$BOUNDS"; do
    [[ -x $tool ]] || { echo "FAIL: $tool is not executable" >&2; exit 1; }
done
[[ -f $MESH ]] || { echo "FAIL: $MESH is missing" >&2; exit 1; }
command -v sqlite3 >/dev/null || { echo "FAIL: the sqlite3 shell is needed" >&2; exit 1; }
command -v python3 >/dev/null || { echo "FAIL: python3 is needed (JSON checks)" >&2; exit 1; }

WORK=$(mktemp -d "${TMPDIR:-/tmp}/cache_cli.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
HEADER='chain,light,receiver,i,j,object,triangle,object2,triangle2,bound'
failures=0
checks=0
pass() { checks=$((checks + 1)); }
fail() {
    checks=$((checks + 1))
    failures=$((failures + 1))
    echo "FAIL: $*" >&2
}

# run NAME EXPECTED_EXIT ARGS...: runs caustics-cache, output in $NAME.out / $NAME.err.
run() {
    local name=$1 expected=$2
    shift 2
    local rc=0
    "$CACHE" "$@" >"$name.out" 2>"$name.err" || rc=$?
    if [[ $rc -eq $expected ]]; then pass; else
        fail "$name: exit $rc, expected $expected ($*): $(head -c 400 "$name.err")"
    fi
}
# expect_in NAME FILE TEXT: FILE contains TEXT (fixed string).
expect_in() {
    if grep -qF -- "$3" "$2"; then pass; else fail "$1: '$3' not in $2: $(head -c 600 "$2")"; fi
}
expect_not_in() {
    if grep -qF -- "$3" "$2"; then fail "$1: '$3' unexpectedly in $2"; else pass; fi
}
# json_check NAME FILE PYTHON_EXPR: the expression (over j = parsed JSON) is true.
json_check() {
    if python3 -c "import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if ($3) else 1)" \
        "$2" 2>/dev/null; then pass; else fail "$1: JSON check '$3' failed on $2"; fi
}

# ---- fixture ---------------------------------------------------------------------------
write_scene() {  # write_scene OUT LIGHTS_JSON
    cat >"$1" <<EOF
{
  "format": "caustics-scene/1",
  "lights": $2,
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "$MESH", "material": "gold"},
    {"quad": {"origin": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"grid_resolution": 32, "alpha": 4.0, "sigma": 1e-3, "min_box": 1e-3}
}
EOF
}
write_scene fresh.json '[{"type": "point", "position": [3, 1, 4], "intensity": [50, 50, 50]},
                         {"type": "point", "position": [-2, 3, 3], "intensity": [9, 9, 9]}]'
write_scene old.json '[{"type": "point", "position": [1, 4, 2], "intensity": [50, 50, 50]}]'
DB=$WORK/cache.db
"$FIXTURE" fresh.json "$DB" >fixture_fresh.txt || { echo "FAIL: fixture (fresh)" >&2; exit 1; }
"$FIXTURE" old.json "$DB" --age-days 40 >fixture_old.txt || { echo "FAIL: fixture (old)" >&2; exit 1; }
mapfile -t FRESH < <(awk '/^stored/ {print $2}' fixture_fresh.txt)
OLD=$(awk '/^stored/ {print $2}' fixture_old.txt)
[[ ${#FRESH[@]} -eq 2 && -n $OLD ]] || { echo "FAIL: fixture stored ${#FRESH[@]}+1 tables" >&2; exit 1; }
K0=${FRESH[0]}
K0_ENTRIES=$(awk -v k="$K0" '$2 == k {print $9}' fixture_fresh.txt)
K0_PAYLOAD=$(awk -v k="$K0" '$2 == k {print $11}' fixture_fresh.txt)
MESH_HASH=$("$BOUNDS" old.json --analyze | grep -oE '[0-9a-f]{32}' | head -1)
total_entries=$(awk '/^stored/ {s += $9} END {print s}' fixture_fresh.txt fixture_old.txt)
total_payload=$(awk '/^stored/ {s += $11} END {print s}' fixture_fresh.txt fixture_old.txt)
db_bytes=$(stat -c %s "$DB")
echo "INFO: 3 tables, $total_entries entries: payload $total_payload bytes" \
     "($(python3 -c "print(f'{$total_payload/$total_entries:.2f}')") B/entry)," \
     "DB file $db_bytes bytes ($(python3 -c "print(f'{$db_bytes/$total_entries:.2f}')") B/entry," \
     "mesh included)"
SUM_BEFORE=$(sha256sum "$DB" | cut -d' ' -f1)

# ---- ls ------------------------------------------------------------------------------
run ls 0 --db "$DB" ls
expect_in ls ls.out "mesh $MESH_HASH"
expect_in ls ls.out "3 tables"
expect_in ls ls.out "3 tables, 1 mesh, $total_entries entries"
for key in "${FRESH[@]}" "$OLD"; do expect_in ls ls.out "$key"; done
grep -E "^  $OLD  R +0 +0 +32 +[0-9]+ .* +40d\$" ls.out >/dev/null && pass ||
    fail "ls: old table line (light 0, res 32, age 40d) not found: $(cat ls.out)"
run ls_json 0 ls --json --db "$DB"
json_check ls_json ls_json.out "len(j['tables']) == 3 and len(j['meshes']) == 1"
json_check ls_json ls_json.out "j['meshes'][0]['hash'] == '$MESH_HASH' and j['meshes'][0]['stored'] and len(j['meshes'][0]['tables']) == 3"
json_check ls_json ls_json.out "sum(t['entries'] for t in j['tables']) == $total_entries"
json_check ls_json ls_json.out "all(t['meshes'] == ['$MESH_HASH'] and t['chain'] == 'R' and t['res'] == 32 for t in j['tables'])"

# ---- show ----------------------------------------------------------------------------
run show 0 --db "$DB" show "$K0"
expect_in show show.out "$K0"
expect_in show show.out "32 x 32 cells"
expect_in show show.out "entries         $K0_ENTRIES"
expect_in show show.out "($K0_PAYLOAD bytes, format version 1)"
expect_in show show.out "mesh            $MESH_HASH"
expect_in show show.out "  light=3 1 4"          # describe_table_key text, as hashed
expect_in show show.out "  grid_resolution=32"
run show_prefix 0 --db "$DB" show "${K0:0:8}"
expect_in show_prefix show_prefix.out "key             $K0"
run show_json 0 --db "$DB" show "$K0" --json
json_check show_json show_json.out "j['key'] == '$K0' and j['entries'] == $K0_ENTRIES and j['payload_bytes'] == $K0_PAYLOAD and j['light'] == 0"
run show_unknown 1 --db "$DB" show 0123456789abcdef0123456789abcdef
expect_in show_unknown show_unknown.err "caustics-cache: error: no table"
run show_bad_key 1 --db "$DB" show xyz
expect_in show_bad_key show_bad_key.err "is not a table key"

# ---- stats ---------------------------------------------------------------------------
run stats 0 --db "$DB" stats
grep -E '^  table_computed +3 ' stats.out >/dev/null && pass || fail "stats: table_computed != 3: $(cat stats.out)"
grep -E '^  mesh_stored +1 ' stats.out >/dev/null && pass || fail "stats: mesh_stored != 1"
grep -E '^  mesh_duplicate +2 ' stats.out >/dev/null && pass || fail "stats: mesh_duplicate != 2"
grep -E '^  store_corrupt_entry +0 ' stats.out >/dev/null && pass || fail "stats: corrupt != 0"
expect_in stats stats.out "tables                3 ($total_entries entries"
run stats_json 0 --db "$DB" stats --json
json_check stats_json stats_json.out "j['counters']['table_computed'] == 3 and j['counters']['table_hit'] == 0 and j['counters']['bytes_served'] == 0"
json_check stats_json stats_json.out "j['store']['tables'] == 3 and j['store']['meshes'] == 1 and j['store']['table_bytes'] == $total_payload and j['store']['schema_version'] == 1"

# ---- verify and export ---------------------------------------------------------------
run verify 0 --db "$DB" verify
expect_in verify verify.out "3 tables verified: 3 ok, 0 bad"
run verify_one 0 --db "$DB" verify "$K0"
expect_in verify_one verify_one.out "ok    $K0"
run verify_json 0 --db "$DB" verify --json
json_check verify_json verify_json.out "j['ok'] == 3 and j['bad'] == 0"

"$BOUNDS" fresh.json --csv bounds.csv --threads 2 -q
run export 0 --db "$DB" export "$K0" --csv export.csv
expect_in export export.out "wrote $K0_ENTRIES entries"
[[ $(head -1 export.csv) == "$HEADER" ]] && pass || fail "export: header is '$(head -1 export.csv)'"
[[ $(($(wc -l <export.csv) - 1)) -eq $K0_ENTRIES ]] && pass || fail "export: row count"
# The same table computed by caustics-bounds (light 0 of the fresh scene): identical rows.
awk -F, 'NR > 1 && $2 == 0' bounds.csv >bounds_light0.csv
tail -n +2 export.csv >export_rows.csv
cmp -s bounds_light0.csv export_rows.csv && pass ||
    fail "export: rows differ from caustics-bounds' light-0 rows"
run export_missing 1 --db "$DB" export 0123456789abcdef0123456789abcdef --csv missing.csv
[[ ! -e missing.csv ]] && pass || fail "export_missing: left a CSV behind"

run evict_dry_key 0 --db "$DB" evict "$K0" --dry-run
expect_in evict_dry_key evict_dry_key.out "would evict table $K0"
run evict_dry_age 0 --db "$DB" evict --older-than 30d --dry-run
expect_in evict_dry_age evict_dry_age.out "would evict table $OLD"
expect_in evict_dry_age evict_dry_age.out "would evict 1 table and 0 meshes"
for key in "${FRESH[@]}"; do expect_not_in evict_dry_age evict_dry_age.out "$key"; done
run evict_dry_json 0 --db "$DB" evict --older-than 4w --dry-run --json
json_check evict_dry_json evict_dry_json.out "j['dry_run'] and [t['key'] for t in j['tables']] == ['$OLD'] and j['meshes'] == []"
SUM_AFTER=$(sha256sum "$DB" | cut -d' ' -f1)
[[ $SUM_BEFORE == "$SUM_AFTER" ]] && pass || fail "read-only commands changed the DB file"

# ---- a damaged blob ------------------------------------------------------------------
cp "$DB" damaged.db
sqlite3 damaged.db "UPDATE payloads SET data = substr(data, 1, 99) ||
  CASE WHEN substr(data, 100, 1) = X'5A' THEN X'A5' ELSE X'5A' END || substr(data, 101)
  WHERE key = X'$K0'"
run verify_damaged 1 --db damaged.db verify
expect_in verify_damaged verify_damaged.out "BAD   $K0  checksum_mismatch"
expect_in verify_damaged verify_damaged.out "3 tables verified: 2 ok, 1 bad"
run export_damaged 1 --db damaged.db export "$K0" --csv damaged.csv
expect_in export_damaged export_damaged.err "no usable table $K0"
[[ ! -e damaged.csv ]] && pass || fail "export_damaged: left a CSV behind"
run evict_damaged 0 --db damaged.db evict "$K0"
expect_in evict_damaged evict_damaged.out "evicted table $K0"
run verify_repaired 0 --db damaged.db verify
expect_in verify_repaired verify_repaired.out "2 tables verified: 2 ok, 0 bad"

# ---- eviction ------------------------------------------------------------------------
run evict_none 0 --db "$DB" evict --older-than 60d   # the old table is 40 days old
expect_in evict_none evict_none.out "evicted 0 tables and 0 meshes"
run evict_age 0 --db "$DB" evict --older-than 30d
expect_in evict_age evict_age.out "evicted table $OLD"
expect_in evict_age evict_age.out "evicted 1 table and 0 meshes"
run ls_after 0 --db "$DB" ls
expect_not_in ls_after ls_after.out "$OLD"
expect_in ls_after ls_after.out "2 tables, 1 mesh"
run evict_key 0 --db "$DB" evict "${FRESH[1]}"
expect_in evict_key evict_key.out "evicted table ${FRESH[1]}"
run evict_key_again 1 --db "$DB" evict "${FRESH[1]}"
expect_in evict_key_again evict_key_again.err "no table ${FRESH[1]}"
run stats_after 0 --db "$DB" stats --json
json_check stats_after stats_after.out "j['counters']['table_evicted'] == 2 and j['store']['tables'] == 1"
sqlite3 "$DB" "PRAGMA integrity_check" >integrity.txt
[[ $(cat integrity.txt) == ok ]] && pass || fail "integrity_check: $(cat integrity.txt)"

# ---- errors --------------------------------------------------------------------------
run no_args 2
expect_in no_args no_args.err "caustics-cache: give exactly one of --server HOST:PORT and --db PATH"
run both 2 --db "$DB" --server 127.0.0.1:1 ls
run no_command 2 --db "$DB"
run unknown_command 2 --db "$DB" frobnicate
expect_in unknown_command unknown_command.err "caustics-cache: unknown command 'frobnicate'"
run bad_duration 2 --db "$DB" evict --older-than 30x
expect_in bad_duration bad_duration.err "--older-than expects a duration"
run no_unit 2 --db "$DB" evict --older-than 30
run show_no_key 2 --db "$DB" show
run dry_run_ls 2 --db "$DB" ls --dry-run
run export_no_csv 2 --db "$DB" export "$K0"
run evict_nothing 2 --db "$DB" evict
run unknown_option 2 --db "$DB" ls --frob
run missing_db 1 --db "$WORK/absent.db" ls
expect_in missing_db missing_db.err "caustics-cache: error:"
[[ ! -e $WORK/absent.db ]] && pass || fail "missing_db: the file was created"
run server 1 --server 127.0.0.1:1 ls
expect_in server server.err "caustics-cache: error:"
# --server is HOST:PORT (common/util/host_port.h): malformed is a usage error (exit 2).
run server_bogus 2 --server bogus ls
expect_in server_bogus server_bogus.err "--server: 'bogus' is not HOST:PORT: missing the :PORT"
run server_port 2 --server 127.0.0.1:99999 ls
expect_in server_port server_port.err "port 99999 is not in [1, 65535]"
run server_zero 2 --server 127.0.0.1:0 ls
run server_v6 1 --server "[::1]:1" ls  # well-formed: a connection error, not usage
# jobs works offline only, and --drop belongs to it.
run jobs_server 2 --server 127.0.0.1:1 jobs
expect_in jobs_server jobs_server.err "jobs works offline only"
run drop_ls 2 --db "$DB" ls --drop --stale
run jobs_list 0 --db "$DB" jobs
expect_in jobs_list jobs_list.out "jobs in db"
cp "$DB" future.db
sqlite3 future.db "PRAGMA user_version = 9"
run future_schema 1 --db future.db ls
expect_in future_schema future_schema.err "schema version 9 is newer than this program's"
run help 0 --help
expect_in help help.out "usage: caustics-cache"

echo "cache_cli: $checks checks, $failures failed"
[[ $failures -eq 0 ]]
