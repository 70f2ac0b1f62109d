#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Command-line integration test for caustics-bounds (docs CONTRACT.md, DESIGN.md section 4).
#
# usage: bounds_cli_test.sh CAUSTICS_BOUNDS MESH_DIR PROJECT_SOURCE_DIR
#
# 1. For every vendored test mesh (tests/data/meshes), writes a small scene (coarse bounding parameters) with a
#    point light and a receiver quad that a caustic lands on, runs caustics-bounds and
#    checks the CSV (header, row shape, chain, ids, cell indices, bounds).
# 2. Checks --analyze, --stats and --debug-key output, and a two-bounce (TT) table's pair
#    rows and --stats pruning stages.
# 3. Feeds broken inputs and checks: non-zero exit, a message naming the offending
#    file/field/line on stderr, and no CSV (or .tmp) left behind; an existing CSV is
#    not clobbered by a failed run.
# Every check runs; the script exits 1 at the end if any failed.
set -euo pipefail

if [[ $# -ne 3 ]]; then
    echo "usage: $0 CAUSTICS_BOUNDS MESH_DIR PROJECT_SOURCE_DIR" >&2
    exit 2
fi
BOUNDS=$1
[[ $BOUNDS == /* ]] || BOUNDS=$PWD/$BOUNDS
MESHES=$(cd "$2" && pwd)
SOURCE_DIR=$3
[[ -x $BOUNDS ]] || { echo "FAIL: $BOUNDS is not executable" >&2; exit 1; }
[[ -d $SOURCE_DIR ]] || { echo "FAIL: $SOURCE_DIR is not a directory" >&2; exit 1; }

WORK=$(mktemp -d "${TMPDIR:-/tmp}/bounds_cli.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

THREADS=${CAUSTICS_TEST_THREADS:-2}
HEADER='chain,light,receiver,i,j,object,triangle,object2,triangle2,bound'
UNBOUNDED='3.40282347e+38'
RES=32
failures=0
checks=0

pass() { checks=$((checks + 1)); }
fail() {
    checks=$((checks + 1))
    failures=$((failures + 1))
    echo "FAIL: $*" >&2
}

# ---- scene generation ---------------------------------------------------------------
# write_scene OUT.json MESH MATERIAL LIGHT_POS QUAD_JSON EFFECTS_JSON
write_scene() {
    local out=$1 mesh=$2 material=$3 light=$4 quad=$5 effects=$6
    cat >"$out" <<EOF
{
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": $light, "intensity": [50, 50, 50]}],
  "materials": {
    "gold":  {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "glass": {"type": "dielectric", "ior": 1.5},
    "water": {"type": "dielectric", "ior": 1.33},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "$mesh", "material": "$material"},
    {"quad": $quad, "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": $effects, "grid_resolution": $RES, "alpha": 4, "sigma": 1e-3,
               "min_box": 1e-3}
}
EOF
}

# Floor quad of the Plane setup at height y; normal = normalize(edge_u x edge_v) = +y,
# i.e. it faces up toward the lights used below.
floor_quad() { echo "{\"origin\": [-3, $1, 3], \"edge_u\": [6, 0, 0], \"edge_v\": [0, 0, -6]}"; }
POOL_QUAD='{"origin": [-8, -2, 8], "edge_u": [16, 0, 0], "edge_v": [0, 0, -16]}'

# ---- CSV validation -----------------------------------------------------------------
# check_csv NAME CSV CHAIN RES: sets ENTRIES to the entry count, reports failures.
# (Not run in a command substitution, so fail() counts in this shell.)
ENTRIES=0
check_csv() {
    local name=$1 csv=$2 chain=$3 res=$4
    ENTRIES=0
    if [[ ! -f $csv ]]; then
        fail "$name: no CSV written"
        return
    fi
    local first
    first=$(head -n 1 "$csv")
    if [[ $first == "$HEADER" ]]; then pass; else fail "$name: header is '$first'"; fi
    local rows
    rows=$(($(wc -l <"$csv") - 1))
    if ((rows >= 1)); then pass; else fail "$name: no entry rows"; fi
    local bad
    bad=$(awk -F, -v chain="$chain" -v res="$res" -v unb="$UNBOUNDED" '
        function isint(s) { return s ~ /^-?[0-9]+$/ }
        NR == 1 { next }
        {
            why = ""
            if (NF != 10) why = "has " NF " fields"
            else if ($1 != chain) why = "chain " $1 " (expected " chain ")"
            else if ($2 != "0" || $3 != "0") why = "light/receiver " $2 "/" $3
            else if (!isint($4) || $4 < 0 || $4 >= res) why = "i out of range"
            else if (!isint($5) || $5 < 0 || $5 >= res) why = "j out of range"
            else if ($6 != "0") why = "object " $6
            else if (!isint($7) || $7 < 0) why = "triangle " $7
            else if ($8 != "-1" || $9 != "-1") why = "object2/triangle2 " $8 "/" $9
            else if (tolower($10) ~ /nan|inf/) why = "non-finite bound"
            else if ($10 != unb && \
                     ($10 !~ /^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$/ || $10 + 0 <= 0))
                why = "bound not a positive number"
            if (why != "") { print "line " NR ": " why ": " $0; if (++n >= 5) exit }
        }' "$csv")
    if [[ -z $bad ]]; then pass; else fail "$name: bad rows:"$'\n'"$bad"; fi
    ENTRIES=$rows
}

# ---- 1. every test mesh -----------------------------------------------------------------
# name | mesh file | material | light | receiver quad | effects | expected chain
# Closed dielectrics would also call for TT under "auto"; the list is pinned to ["T"]
# here to keep the run short and every row one-bounce (auto is checked with --analyze).
SCENES=(
    "plane_low|plane_low.obj|gold|[3, 1, 4]|$(floor_quad -2.3)|\"auto\"|R"
    "plane|plane.obj|gold|[3, 1, 4]|$(floor_quad -1.1)|\"auto\"|R"
    "plane1k|plane1k.obj|gold|[3, 1, 4]|$(floor_quad 0)|\"auto\"|R"
    "plane7k|plane7k.obj|gold|[3, 1, 4]|$(floor_quad 0)|\"auto\"|R"
    "bunny200|bunny200.obj|gold|[3, 1, 4]|$(floor_quad 0)|\"auto\"|R"
    "slab|slab.obj|glass|[1, 2, -2]|$(floor_quad 0)|[\"T\"]|T"
    "ball80|ball80.obj|glass|[1, 4, 0.5]|$(floor_quad -1.5)|[\"T\"]|T"
    "ball320|ball320.obj|glass|[1, 4, 0.5]|$(floor_quad -1.5)|[\"T\"]|T"
    "stdsphere|stdsphere.obj|glass|[1, 4, 0.5]|$(floor_quad -1.6)|[\"T\"]|T"
    "pool4k|pool4k.obj|water|[-2, 3, 4]|$POOL_QUAD|\"auto\"|T"
)

echo "caustics-bounds: $BOUNDS"
echo "meshes: $MESHES (grid $RES, alpha 4, sigma 1e-3, min_box 1e-3, $THREADS threads)"
mkdir -p "$WORK/scenes/meshes"
for spec in "${SCENES[@]}"; do
    IFS='|' read -r name mesh material light quad effects chain <<<"$spec"
    # BOUNDS_CLI_ONLY="plane_low plane" restricts the list when debugging by hand.
    if [[ -n ${BOUNDS_CLI_ONLY:-} && " $BOUNDS_CLI_ONLY " != *" $name "* ]]; then continue; fi
    if [[ ! -f $MESHES/$mesh ]]; then
        fail "$name: mesh $MESHES/$mesh is missing"
        continue
    fi
    # Alternate absolute mesh paths and paths relative to the scene file.
    if [[ $name == plane || $name == ball80 || $name == pool4k ]]; then
        cp "$MESHES/$mesh" "$WORK/scenes/meshes/$mesh"
        mesh_ref="meshes/$mesh"
    else
        mesh_ref="$MESHES/$mesh"
    fi
    scene=$WORK/scenes/$name.json
    csv=$WORK/$name.csv
    write_scene "$scene" "$mesh_ref" "$material" "$light" "$quad" "$effects"
    start=$(date +%s.%N)
    rc=0
    "$BOUNDS" "$scene" --csv "$csv" --threads "$THREADS" >"$WORK/$name.out" 2>"$WORK/$name.err" \
        || rc=$?
    end=$(date +%s.%N)
    if ((rc == 0)); then pass; else
        fail "$name: exit status $rc"
        sed 's/^/    /' "$WORK/$name.err" >&2
    fi
    # Triangle count from the scene summary ("  N triangles (... degenerate, skipped)").
    tris=$(grep -m1 -o '^ *[0-9]* triangles' "$WORK/$name.out" | grep -o '[0-9]*' || true)
    check_csv "$name" "$csv" "$chain" "$RES"
    entries=$ENTRIES
    if [[ -n $tris ]] && [[ -f $csv ]]; then
        max_tri=$(awk -F, 'NR > 1 && $7 + 0 > m { m = $7 + 0 } END { print m + 0 }' "$csv")
        if ((max_tri < tris)); then pass; else
            fail "$name: triangle id $max_tri >= triangle count $tris"
        fi
    else
        fail "$name: no triangle count in the scene summary"
    fi
    if grep -q "^wrote $entries entries of 1 table(s) to $csv\$" "$WORK/$name.out"; then pass; else
        fail "$name: summary line 'wrote $entries entries of 1 table(s)' missing"
    fi
    ! compgen -G "$csv.tmp*" >/dev/null || fail "$name: $csv.tmp* left behind"
    printf '%-10s %-6s %6s triangles %8s entries %7.2f s\n' "$name" "$chain" "${tris:-?}" \
        "$entries" "$(echo "$end - $start" | bc)"
done

# ---- 2. --analyze, --stats, --debug-key, -q -----------------------------------------
write_scene "$WORK/slab_auto.json" "$MESHES/slab.obj" glass "[1, 2, -2]" "$(floor_quad 0)" \
    '"auto"'
rc=0
"$BOUNDS" "$WORK/slab_auto.json" --analyze >"$WORK/analyze.out" 2>"$WORK/analyze.err" || rc=$?
if ((rc == 0)); then pass; else fail "--analyze: exit status $rc"; fi
if grep -q '^effects (auto): \[T, TT\]' "$WORK/analyze.out"; then pass; else
    fail "--analyze: no 'effects (auto): [T, TT]' line for the closed glass slab"
fi
if grep -q 'receiver 0: object 1, area 36 m^2, normal (0, 1, 0)' "$WORK/analyze.out"; then pass
else fail "--analyze: receiver line missing"; fi
if grep -q 'hash [0-9a-f]\{32\}' "$WORK/analyze.out"; then pass; else
    fail "--analyze: no mesh content hash"
fi
if grep -q '^table \|^wrote ' "$WORK/analyze.out"; then fail "--analyze computed tables"; else pass; fi
rc=0
"$BOUNDS" "$WORK/scenes/plane_low.json" --analyze -q >"$WORK/analyze_q.out" 2>&1 || rc=$?
if ((rc == 0)) && grep -q '^effects (auto): \[R\]' "$WORK/analyze_q.out"; then pass; else
    fail "--analyze -q: exit $rc or no 'effects (auto): [R]' line"
fi

rc=0
"$BOUNDS" "$WORK/scenes/plane_low.json" --csv "$WORK/stats.csv" --threads 1 --stats -q \
    --debug-key >"$WORK/stats.out" 2>"$WORK/stats.err" || rc=$?
if ((rc == 0)); then pass; else fail "--stats: exit status $rc"; fi
for pattern in '^table R light 0 receiver 0 (key [0-9a-f]\{32\})' \
    '^  triangles 29, nodes [0-9]*' 'certified sub-domains [0-9]*, unbounded leaves' \
    '^  entries [0-9]*, max per cell [0-9]*' '^  wall [0-9.]* s; bounding CPU'; do
    if grep -q "$pattern" "$WORK/stats.out"; then pass; else
        fail "--stats: no line matching '$pattern'"
    fi
done
stats_entries=$(sed -n 's/^  entries \([0-9]*\),.*/\1/p' "$WORK/stats.out")
csv_entries=$(($(wc -l <"$WORK/stats.csv") - 1))
if [[ $stats_entries == "$csv_entries" ]]; then pass; else
    fail "--stats: entries $stats_entries but the CSV has $csv_entries rows"
fi
if grep -q '^scene: \|^wrote ' "$WORK/stats.out"; then fail "-q still printed the summary"; else pass; fi
if [[ -s $WORK/stats.err ]]; then fail "-q: stderr not empty: $(head -c 300 "$WORK/stats.err")"; else pass; fi
if [[ -s $WORK/stats.out ]] && grep -qi 'key' "$WORK/stats.out"; then pass; else
    fail "--debug-key printed nothing"
fi
# Deterministic: the same scene with another thread count gives the same table.
"$BOUNDS" "$WORK/scenes/plane_low.json" --csv "$WORK/stats2.csv" --threads 2 -q \
    >/dev/null 2>&1 || true
if cmp -s <(sort "$WORK/stats.csv") <(sort "$WORK/stats2.csv"); then pass; else
    fail "plane_low: --threads 1 and --threads 2 tables differ"
fi

# ---- 2b. a two-bounce table (TT through a glass cube): pair rows and --stats stages ------
# The cube [-0.5, 0.5]^3 + (0, 1, 0), flat outward normals: 12 triangles, light above.
cat >"$WORK/cube.obj" <<'CUBE'
v -0.5 0.5 -0.5
v 0.5 0.5 -0.5
v 0.5 0.5 0.5
v -0.5 0.5 0.5
v -0.5 1.5 -0.5
v 0.5 1.5 -0.5
v 0.5 1.5 0.5
v -0.5 1.5 0.5
vn 0 -1 0
vn 0 1 0
vn 1 0 0
vn -1 0 0
vn 0 0 1
vn 0 0 -1
f 1//1 2//1 3//1
f 1//1 3//1 4//1
f 5//2 8//2 7//2
f 5//2 7//2 6//2
f 2//3 6//3 7//3
f 2//3 7//3 3//3
f 1//4 4//4 8//4
f 1//4 8//4 5//4
f 4//5 3//5 7//5
f 4//5 7//5 8//5
f 1//6 5//6 6//6
f 1//6 6//6 2//6
CUBE
cat >"$WORK/cube.json" <<CUBEJSON
{
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.2, 3, 0.1], "intensity": [50, 50, 50]}],
  "materials": {"glass": {"type": "dielectric", "ior": 1.5},
                "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [
    {"mesh": "cube.obj", "material": "glass"},
    {"quad": $(floor_quad 0), "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": ["TT"], "grid_resolution": 16, "alpha": 4, "sigma": 1e-3,
               "min_box": 1e-2}
}
CUBEJSON
rc=0
"$BOUNDS" "$WORK/cube.json" --csv "$WORK/cube.csv" --threads "$THREADS" --stats -q \
    >"$WORK/cube.out" 2>"$WORK/cube.err" || rc=$?
if ((rc == 0)); then pass; else fail "TT cube: exit status $rc: $(head -c 300 "$WORK/cube.err")"; fi
for pattern in '^table TT light 0 receiver 0 (key [0-9a-f]\{32\})' \
    '^  triangles 12; pairs by pruning stage: all 144, distinct 132, facing [0-9]*, direction [0-9]*, sides [0-9]*, half_vector [0-9]*, domain [0-9]* (candidates' \
    '^  pairs bounded [0-9]*, skipped [0-9]*; nodes [0-9]*' \
    '^  certified sub-domains [0-9]*, uncertified leaves [0-9]*' \
    '^  entries [1-9][0-9]*, max per cell' '^  wall [0-9.]* s; bounding CPU [0-9.]* s = [0-9.]* ms per pair'; do
    if grep -q "$pattern" "$WORK/cube.out"; then pass; else
        fail "TT cube --stats: no line matching '$pattern': $(cat "$WORK/cube.out")"
    fi
done
# Every row is a pair on the cube (object 0 twice), two different triangles < 12, and the
# stage counts never grow.
bad=$(awk -F, 'NR == 1 { next }
    { if (NF != 10 || $1 != "TT" || $6 != "0" || $8 != "0" || $7 == $9 || $7 < 0 || $7 >= 12 ||
          $9 < 0 || $9 >= 12 || $10 + 0 <= 0) { print "line " NR ": " $0; exit } }' "$WORK/cube.csv")
if [[ -z $bad && $(head -n 1 "$WORK/cube.csv") == "$HEADER" ]]; then pass; else
    fail "TT cube CSV: $bad"; fi
stages=$(sed -n 's/.*all \([0-9]*\), distinct \([0-9]*\), facing \([0-9]*\), direction \([0-9]*\), sides \([0-9]*\), half_vector \([0-9]*\), domain \([0-9]*\).*/\1 \2 \3 \4 \5 \6 \7/p' "$WORK/cube.out")
if awk -v s="$stages" 'BEGIN { n = split(s, a, " "); if (n != 7) exit 1;
        for (k = 2; k <= n; ++k) if (a[k] + 0 > a[k - 1] + 0) exit 1; exit !(a[7] > 0) }'; then
    pass; else fail "TT cube: stage counts '$stages' grow or are empty"; fi
cube_entries=$(sed -n 's/^  entries \([0-9]*\),.*/\1/p' "$WORK/cube.out")
if [[ $cube_entries == "$(($(wc -l <"$WORK/cube.csv") - 1))" ]]; then pass; else
    fail "TT cube: --stats entries $cube_entries differ from the CSV rows"; fi

"$BOUNDS" --help >"$WORK/help.out" 2>&1 && grep -q '^usage: caustics-bounds' "$WORK/help.out" \
    && pass || fail "--help"
"$BOUNDS" --version >"$WORK/version.out" 2>&1 && grep -q '^caustics-bounds ' "$WORK/version.out" \
    && pass || fail "--version"

# ---- 3. broken inputs ---------------------------------------------------------------
# expect_failure NAME EXPECTED_STATUS STDERR_REGEX ARGS...
# The command runs in $WORK/bad with --csv bad.csv (unless ARGS say otherwise); afterwards
# neither bad.csv nor bad.csv.tmp may exist.
mkdir -p "$WORK/bad"
# True when a temporary CSV (OUT.tmp.<pid>) is left next to OUT.
temp_left() { compgen -G "$1.tmp*" >/dev/null; }
expect_failure() {
    local name=$1 status=$2 pattern=$3
    shift 3
    rm -f "$WORK/bad/bad.csv" "$WORK"/bad/bad.csv.tmp*
    local rc=0
    (cd "$WORK/bad" && "$BOUNDS" "$@") >"$WORK/bad/$name.out" 2>"$WORK/bad/$name.err" || rc=$?
    if ((rc == 0)); then
        fail "$name: exit status 0 (expected $status)"
    elif [[ $status != any && $rc != "$status" ]]; then
        fail "$name: exit status $rc (expected $status)"
    elif ((rc > 128)); then
        fail "$name: killed by signal $((rc - 128))"
    else
        pass
    fi
    if grep -q -- "$pattern" "$WORK/bad/$name.err"; then pass; else
        fail "$name: stderr does not match '$pattern':"$'\n'"$(sed 's/^/    /' "$WORK/bad/$name.err")"
    fi
    if [[ -e $WORK/bad/bad.csv ]] || temp_left "$WORK/bad/bad.csv"; then
        fail "$name: output file left behind: $(ls "$WORK"/bad/bad.csv* | tr '\n' ' ')"
    else
        pass
    fi
}

B=$WORK/bad
cp "$WORK/scenes/plane_low.json" "$B/good.json"
sed -i "s|\"mesh\": \"[^\"]*\"|\"mesh\": \"$MESHES/plane_low.obj\"|" "$B/good.json"
# Sanity: the base scene of the broken variants works.
if (cd "$B" && "$BOUNDS" good.json --csv good.csv -q >/dev/null 2>&1) && [[ -s $B/good.csv ]]
then pass; else fail "broken-input base scene does not run"; fi

# Missing scene file: named in the message.
expect_failure missing_scene 1 'no_such_scene\.json' no_such_scene.json --csv bad.csv -q

# Malformed JSON: a missing comma on line 3; the message names file:line.
printf '{\n  "format": "caustics-scene/1"\n  "lights": []\n}\n' >"$B/malformed.json"
expect_failure malformed_json 1 'malformed\.json:3:.*malformed JSON' malformed.json --csv bad.csv -q

# Unknown key (a typo of grid_resolution).
sed 's/"grid_resolution"/"grid_resolutoin"/' "$B/good.json" >"$B/unknown_key.json"
expect_failure unknown_key 1 'unknown_key\.json: .*grid_resolutoin.*unknown key' \
    unknown_key.json --csv bad.csv -q

# NaN-like number: 1e999 overflows a double.
sed 's/"alpha": 4/"alpha": 1e999/' "$B/good.json" >"$B/overflow.json"
expect_failure overflow_number 1 'overflow\.json: caustics\.alpha: non-finite' \
    overflow.json --csv bad.csv -q
# Also inside an array (a light position).
sed 's/"position": \[3, 1, 4\]/"position": [3, 1e999, 4]/' "$B/good.json" >"$B/overflow2.json"
expect_failure overflow_vector 1 'overflow2\.json: lights\[0\]\.position\[1\]: non-finite' \
    overflow2.json --csv bad.csv -q

# Missing mesh file (relative path: resolved next to the scene).
sed "s|\"mesh\": \"[^\"]*\"|\"mesh\": \"meshes/no_such_mesh.obj\"|" "$B/good.json" \
    >"$B/missing_mesh.json"
expect_failure missing_mesh 1 'no_such_mesh\.obj' missing_mesh.json --csv bad.csv -q

# Mesh with a bad face index (vertex 7 of 4) on line 6 of a small OBJ.
cat >"$B/bad_index.obj" <<'EOF'
# four vertices, second face points past them
v 0 0 0
v 1 0 0
v 1 1 0
f 1 2 3
f 1 3 7
EOF
sed "s|\"mesh\": \"[^\"]*\"|\"mesh\": \"bad_index.obj\"|" "$B/good.json" >"$B/bad_index.json"
expect_failure bad_face_index 1 'bad_index\.obj:6.*vertex index' bad_index.json --csv bad.csv -q

# Unknown material name in an object.
sed 's/"material": "gold"/"material": "silver"/' "$B/good.json" >"$B/unknown_material.json"
expect_failure unknown_material 1 'unknown_material\.json: objects\[0\]\.material.*silver' \
    unknown_material.json --csv bad.csv -q

# Usage errors: exit 2 with a message naming the flag.
expect_failure csv_missing 2 '\-\-csv OUT\.csv is required' good.json -q
expect_failure csv_no_value 2 '\-\-csv needs a value' good.json -q --csv
expect_failure unknown_option 2 "unknown option '--bogus'" good.json --csv bad.csv --bogus
expect_failure threads_zero 2 "\-\-threads expects an integer in \[1, 4096\], got '0'" \
    good.json --csv bad.csv --threads 0
expect_failure threads_text 2 "\-\-threads expects an integer.*got 'two'" \
    good.json --csv bad.csv --threads two
expect_failure no_scene 2 'no scene given' --csv bad.csv

# A failed run must not clobber an existing CSV.
printf 'keep me\n' >"$B/existing.csv"
rc=0
(cd "$B" && "$BOUNDS" unknown_material.json --csv existing.csv -q) >/dev/null 2>&1 || rc=$?
if ((rc != 0)) && [[ $(cat "$B/existing.csv") == "keep me" ]] && ! temp_left "$B/existing.csv"
then pass; else fail "existing CSV clobbered by a failed scene load (rc $rc)"; fi
rc=0
(cd "$B" && "$BOUNDS" bad_index.json --csv existing.csv -q) >/dev/null 2>&1 || rc=$?
if ((rc != 0)) && [[ $(cat "$B/existing.csv") == "keep me" ]]; then pass; else
    fail "existing CSV clobbered by a failed mesh load (rc $rc)"
fi
rc=0
(cd "$B" && "$BOUNDS" good.json --csv existing.csv -q --threads 0) >/dev/null 2>&1 || rc=$?
if ((rc != 0)) && [[ $(cat "$B/existing.csv") == "keep me" ]]; then pass; else
    fail "existing CSV clobbered by a usage error (rc $rc)"
fi
# An unwritable output location fails cleanly, naming the path.
expect_failure unwritable_csv 1 'no_such_dir/out\.csv' good.json --csv no_such_dir/out.csv -q
# --csv naming an existing directory: the table is computed, the final rename fails. The
# run must fail, name the path, and remove its temporary file (CSV_DIR.tmp.<pid>).
mkdir -p "$B/csv_dir"
rc=0
(cd "$B" && "$BOUNDS" good.json --csv csv_dir -q) >/dev/null 2>"$B/csv_dir.err" || rc=$?
if ((rc == 1)); then pass; else fail "csv_is_directory: exit status $rc (expected 1)"; fi
if grep -q 'csv_dir' "$B/csv_dir.err"; then pass; else fail "csv_is_directory: path not named"; fi
if temp_left "$B/csv_dir"; then
    fail "csv_is_directory: temporary file $(ls "$B"/csv_dir.tmp*) left behind after" \
        "the rename failed"
else
    pass
fi

echo "bounds_cli: $checks checks, $failures failed"
((failures == 0))
