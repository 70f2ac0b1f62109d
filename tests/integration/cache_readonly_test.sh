#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# caustics-cache --db on a DB file the user may read but not write (issue 14.9; the
# systemd layout: the DB belongs to the service user): every read-only command works,
# no -wal, -shm or .lock file appears, and the file's bytes stay the same.
# The copy is mode 0444 in a 0555 folder. Root ignores file modes, so as root the
# commands run as the user nobody (setpriv) when possible; the checks that no file
# appears and no byte changes hold for root too.
#
# usage: cache_readonly_test.sh CAUSTICS_CACHE CACHE_FIXTURE PROJECT_SOURCE_DIR
set -uo pipefail
abs() { [[ $1 == /* ]] && echo "$1" || echo "$PWD/$1"; }
CACHE=$(abs "$1") FIXTURE=$(abs "$2") SOURCE_DIR=$(abs "$3")
MESH=$SOURCE_DIR/examples/plane/meshes/plane1k.obj
WORK=$(mktemp -d "${TMPDIR:-/tmp}/cache_readonly.XXXXXX")
trap 'chmod -R u+w "$WORK"; rm -rf "$WORK"' EXIT
chmod 755 "$WORK"
cd "$WORK" || exit 1
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }

as_user=()
if [[ $(id -u) -eq 0 ]] && command -v setpriv >/dev/null &&
   setpriv --reuid=65534 --regid=65534 --clear-groups test -x "$CACHE" 2>/dev/null; then
    as_user=(setpriv --reuid=65534 --regid=65534 --clear-groups)
    echo "running the commands as uid 65534 (nobody)"
elif [[ $(id -u) -eq 0 ]]; then
    echo "note: root, and no way to run as nobody: file modes are not enforced here"
fi

cat >scene.json <<EOF
{"format": "caustics-scene/1",
 "lights": [{"type": "point", "position": [3, 1, 4], "intensity": [50, 50, 50]}],
 "materials": {"gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442],
                        "k": [3.982, 2.385, 1.603]},
               "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
 "objects": [{"mesh": "$MESH", "material": "gold"},
   {"quad": {"origin": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
    "material": "floor", "receiver": true}],
 "caustics": {"grid_resolution": 16, "alpha": 4.0, "sigma": 1e-3, "min_box": 1e-3}}
EOF
mkdir rw ro out
"$FIXTURE" scene.json rw/cache.db >fixture.txt || { echo "FAIL: fixture" >&2; exit 1; }
KEY=$(awk '/^stored/ {print $2; exit}' fixture.txt)
[[ ${#KEY} -eq 32 ]] || { echo "FAIL: no key from the fixture" >&2; exit 1; }
[[ ! -e rw/cache.db-wal ]] || fail "the fixture left a -wal file (not a clean close)"
cp rw/cache.db ro/cache.db
chmod 444 ro/cache.db
chmod 555 ro
chmod 777 out
before=$(sha256sum ro/cache.db | cut -d' ' -f1)

# ro NAME ARGS...: caustics-cache --db ro/cache.db ARGS... succeeds.
ro() {
    local name=$1
    shift
    local rc=0
    "${as_user[@]}" "$CACHE" --db "$WORK/ro/cache.db" "$@" >"out/$name.out" \
        2>"out/$name.err" || rc=$?
    [[ $rc -eq 0 ]] || fail "$name ($*): exit $rc: $(head -c 300 "out/$name.err")"
}
ro ls ls
ro ls_json ls --json
ro show show "$KEY"
ro show_json show "$KEY" --json
ro stats stats
ro stats_json stats --json
ro verify verify
ro verify_key verify "$KEY"
ro export export "$KEY" --csv "$WORK/out/t.csv"
ro dry_evict evict "$KEY" --dry-run
ro dry_evict_old evict --older-than 0s --dry-run
ro jobs jobs
ro jobs_json jobs --json
grep -q "$KEY" out/ls.out || fail "ls does not list $KEY: $(cat out/ls.out)"
grep -q "^chain,light" out/t.csv || fail "export wrote no CSV"
grep -q "verified" out/verify.out || grep -q "ok" out/verify.out || fail "verify: $(cat out/verify.out)"

leftovers=$(ls -A ro | grep -v '^cache\.db$')
[[ -z $leftovers ]] || fail "files appeared beside the read-only DB: $leftovers"
after=$(sha256sum ro/cache.db | cut -d' ' -f1)
[[ $before == "$after" ]] || fail "the read-only DB's bytes changed"

if [[ $failures -gt 0 ]]; then
    echo "cache_readonly: $failures check(s) failed" >&2
    exit 1
fi
echo "cache_readonly: all checks passed"
