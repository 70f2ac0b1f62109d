#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Command-line integration test for caustics-render (CONTRACT.md).
#
# usage: render_cli_test.sh CAUSTICS_RENDER CAUSTICS_IMGDIFF MESH_DIR
#
# Renders a tiny scene (plane_low.obj from tests/data/meshes in gold over a floor, 32 x 24 pixels, a
# 16 x 16 grid) in every mode and reads the EXR files back with caustics-imgdiff:
# provenance attributes, determinism across runs and thread counts, tiles that add up to
# the whole image, irradiance maps (one and two receivers), the PNG preview, the time
# budget, and the glass slab (slab.obj: TT light-traced, skipped with a warning by bounded
# mode). Then feeds broken inputs and checks: the exit status (1 bad input, 2 usage), a
# message naming the file / flag, and no output (or temporary) file left behind; an
# existing output is not clobbered by a failed run. Every check runs; exit 1 if any failed.
set -euo pipefail

if [[ $# -ne 3 ]]; then
    echo "usage: $0 CAUSTICS_RENDER CAUSTICS_IMGDIFF MESH_DIR" >&2
    exit 2
fi
RENDER=$1
IMGDIFF=$2
[[ $RENDER == /* ]] || RENDER=$PWD/$RENDER
[[ $IMGDIFF == /* ]] || IMGDIFF=$PWD/$IMGDIFF
MESHES=$(cd "$3" && pwd)
[[ -x $RENDER ]] || { echo "FAIL: $RENDER is not executable" >&2; exit 1; }
[[ -x $IMGDIFF ]] || { echo "FAIL: $IMGDIFF is not executable" >&2; exit 1; }

WORK=$(mktemp -d "${TMPDIR:-/tmp}/render_cli.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
# The embedded table cache goes to $XDG_CACHE_HOME/caustics/cache.db: keep it in here.
export XDG_CACHE_HOME=$WORK/xdg-cache
failures=0
checks=0
pass() { checks=$((checks + 1)); }
fail() {
    checks=$((checks + 1))
    failures=$((failures + 1))
    echo "FAIL: $*" >&2
}

# write_scene OUT.json EXTRA_OBJECTS: plane_low in gold over a floor, plus extra objects.
write_scene() {
    cat >"$1" <<EOF
{
  "format": "caustics-scene/1",
  "camera": {"eye": [4, 2, 5], "target": [0, -2, 0], "up": [0, 1, 0], "fov_deg": 50,
             "width": 32, "height": 24},
  "lights": [{"type": "point", "position": [3, 1, 4], "intensity": [50, 50, 50]}],
  "materials": {
    "gold":  {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "$MESHES/plane_low.obj", "material": "gold"},
    {"quad": {"origin": [-3, -2.3, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true}$2
  ],
  "caustics": {"effects": "auto", "grid_resolution": 16, "alpha": 4, "sigma": 1e-3,
               "min_box": 1e-3},
  "render": {"spp": 2, "gamma": 50, "seed": 3}
}
EOF
}
write_scene scene.json ""
write_scene two.json ',
    {"quad": {"origin": [-3, -2.3, -3], "edge_u": [6, 0, 0], "edge_v": [0, 4, 0]},
     "material": "floor", "receiver": true}'

# run NAME ARGS...: runs caustics-render -q, status in RC, output in NAME.out / NAME.err.
RC=0
run() {
    local name=$1
    shift
    RC=0
    "$RENDER" "$@" >"$name.out" 2>"$name.err" || RC=$?
}
# attr FILE NAME: prints attribute NAME of FILE (empty if absent).
attr() { "$IMGDIFF" --attributes "$1" | sed -n "s/^$2=//p"; }
# diff_field TEST REF FIELD [--layer L]: a field of caustics-imgdiff's CSV line
# (1 relmse, 3 mse, 4 mean_test, 5 mean_ref, 6 values).
diff_field() {
    local t=$1 r=$2 f=$3
    shift 3
    "$IMGDIFF" "$t" "$r" "$@" | cut -d, -f"$f"
}
expect_attr() {  # FILE NAME VALUE
    local got
    got=$(attr "$1" "$2")
    if [[ $got == "$3" ]]; then pass; else fail "$1: attribute $2 is '$got', expected '$3'"; fi
}
expect_ok() {  # NAME
    if ((RC == 0)); then pass; else
        fail "$1: exit status $RC"
        sed 's/^/    /' "$1.err" >&2
    fi
}

# ---- 1. bounded render and its provenance ---------------------------------------------
run bounded scene.json --out bounded.exr -q --threads 2 --mode bounded
expect_ok bounded
expect_attr bounded.exr mode bounded
expect_attr bounded.exr spp 2
expect_attr bounded.exr seed 3
expect_attr bounded.exr gamma 50
expect_attr bounded.exr gamma_mode fixed
expect_attr bounded.exr tile 0/1
expect_attr bounded.exr tile_first_row 0
expect_attr bounded.exr tile_last_row 24
expect_attr bounded.exr image camera
expect_attr bounded.exr scene scene.json
[[ $(attr bounded.exr scene_hash) =~ ^[0-9a-f]{32}$ ]] && pass || fail "scene_hash malformed"
[[ $(attr bounded.exr table_keys) =~ ^R/0/0=[0-9a-f]{32}$ ]] && pass ||
    fail "table_keys is '$(attr bounded.exr table_keys)'"
[[ -n $(attr bounded.exr caustics_version) ]] && pass || fail "no caustics_version"
awk -v p="$(attr bounded.exr precompute_seconds)" -v r="$(attr bounded.exr render_seconds)" \
    'BEGIN { exit !(p > 0 && r > 0) }' && pass || fail "precompute/render seconds not > 0"
# The caustic AOV is there and lit; the image has 32 x 24 x 3 values.
awk -v m="$(diff_field bounded.exr bounded.exr 4 --layer caustic)" 'BEGIN { exit !(m > 0) }' &&
    pass || fail "caustic AOV is black or missing"
[[ $(diff_field bounded.exr bounded.exr 6) == 2304 ]] && pass || fail "image is not 32 x 24"

# ---- 2. determinism: same run, other thread count, other seed --------------------------
run again scene.json --out again.exr -q --threads 1 --mode bounded
expect_ok again
[[ $(diff_field again.exr bounded.exr 3) == 0 ]] && pass || fail "1 vs 2 threads differ"
run seed9 scene.json --out seed9.exr -q --seed 9 --mode bounded
expect_ok seed9
expect_attr seed9.exr seed 9
[[ $(diff_field seed9.exr bounded.exr 3) != 0 ]] && pass || fail "--seed 9 gave the same image"

# ---- 3. enumerate and lighttrace ---------------------------------------------------------
run enumerate scene.json --out enumerate.exr -q --mode enumerate --spp 1
expect_ok enumerate
expect_attr enumerate.exr mode enumerate
expect_attr enumerate.exr spp 1
run lighttrace scene.json --out lighttrace.exr -q --mode lighttrace --photons 5000
expect_ok lighttrace
expect_attr lighttrace.exr mode lighttrace
expect_attr lighttrace.exr table_keys ""
expect_attr lighttrace.exr precompute_seconds 0
expect_attr lighttrace.exr photons_per_pass 5000
awk -v m="$(diff_field lighttrace.exr lighttrace.exr 4 --layer caustic)" \
    'BEGIN { exit !(m > 0) }' && pass || fail "lighttrace caustic AOV is black"

# ---- 3b. auto (the default mode): MIS of bounded and light tracing ----------------------
run auto scene.json --out auto.exr -q --threads 2
expect_ok auto
expect_attr auto.exr mode auto
expect_attr auto.exr mis balance
expect_attr auto.exr gamma 50
awk -v n="$(attr auto.exr photons_per_pass)" 'BEGIN { exit !(n > 0) }' && pass ||
    fail "auto traced no photons"
awk -v m="$(diff_field auto.exr auto.exr 4 --layer caustic)" 'BEGIN { exit !(m > 0) }' &&
    pass || fail "auto caustic AOV is black"
run auto1 scene.json --out auto1.exr -q --threads 1 --mode auto
[[ $(diff_field auto1.exr auto.exr 3) == 0 ]] && pass || fail "auto: 1 vs 2 threads differ"
run autopower scene.json --out autopower.exr -q --mis power --photons 300
expect_attr autopower.exr mis power
expect_attr autopower.exr photons_per_pass 300
sum=0
for i in 0 1; do
    run autotile$i scene.json --out autotile$i.exr -q --tile $i/2
    sum=$(awk -v s="$sum" -v m="$(diff_field autotile$i.exr auto.exr 4)" 'BEGIN { print s + m }')
done
whole=$(diff_field auto.exr auto.exr 4)
awk -v s="$sum" -v w="$whole" 'BEGIN { d = s - w; exit !(d * d <= 1e-10 * w * w) }' && pass ||
    fail "auto tile means sum to $sum, the whole image's mean is $whole"
# The scene's render.mode is the default --mode; --mode overrides it.
sed 's/"render": {/"render": {"mode": "bounded", /' scene.json >scene_bounded.json
run scenemode scene_bounded.json --out scenemode.exr -q --threads 2
expect_attr scenemode.exr mode bounded
[[ $(diff_field scenemode.exr bounded.exr 3) == 0 ]] && pass ||
    fail "render.mode bounded differs from --mode bounded"
run scenemode2 scene_bounded.json --out scenemode2.exr -q --mode enumerate --spp 1
expect_attr scenemode2.exr mode enumerate

# ---- 4. tiles: rows recorded, parts add up to the whole image --------------------------
sum=0
for i in 0 1 2; do
    run tile$i scene.json --out tile$i.exr -q --tile $i/3 --mode bounded
    expect_ok tile$i
    expect_attr tile$i.exr tile $i/3
    expect_attr tile$i.exr tile_first_row $((i * 8))
    expect_attr tile$i.exr tile_last_row $((i * 8 + 8))
    sum=$(awk -v s="$sum" -v m="$(diff_field tile$i.exr bounded.exr 4)" 'BEGIN { print s + m }')
done
whole=$(diff_field bounded.exr bounded.exr 4)
awk -v s="$sum" -v w="$whole" 'BEGIN { d = s - w; exit !(d * d <= 1e-10 * w * w) }' && pass ||
    fail "tile means sum to $sum, the whole image's mean is $whole"

# ---- 5. irradiance maps: one receiver -> OUT.exr, two -> OUT.<r>.exr -------------------
run map1 scene.json --out map.exr -q --irradiance-map --spp 2
expect_ok map1
expect_attr map.exr image irradiance-map
expect_attr map.exr receiver 0
[[ $(diff_field map.exr map.exr 6) == 768 ]] && pass || fail "map is not 16 x 16"
awk -v m="$(diff_field map.exr map.exr 4)" 'BEGIN { exit !(m > 0) }' && pass ||
    fail "irradiance map is black"
run map2 two.json --out maps.exr -q --irradiance-map --spp 1 --mode lighttrace
expect_ok map2
[[ -f maps.0.exr && -f maps.1.exr && ! -e maps.exr ]] && pass ||
    fail "two receivers: expected maps.0.exr and maps.1.exr only"
expect_attr maps.1.exr receiver 1

# ---- 5b. two-bounce chains: light-traced, skipped with a reason by the table modes -------
cat >slab.json <<SLAB
{
  "format": "caustics-scene/1",
  "camera": {"eye": [0.6, 3.2, 4.6], "target": [0, 0, 1.3], "width": 32, "height": 18},
  "lights": [{"type": "point", "position": [1, 2, -2], "intensity": [30, 30, 30]}],
  "materials": {"glass": {"type": "dielectric", "ior": 1.5},
                "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [
    {"mesh": "$MESHES/slab.obj", "material": "glass"},
    {"quad": {"origin": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 8, "alpha": 4, "sigma": 1e-3,
               "min_box": 1e-2}
}
SLAB
run slab_lt slab.json --out slab_lt.exr --mode lighttrace --spp 1 --photons 20000 --threads 2
expect_ok slab_lt
grep -q '^lighttrace: photons follow chains T, TT$' slab_lt.out && pass ||
    fail "lighttrace on the slab: no 'photons follow chains T, TT' line"
awk -v m="$(diff_field slab_lt.exr slab_lt.exr 4 --layer caustic)" 'BEGIN { exit !(m > 0) }' &&
    pass || fail "lighttrace on the slab: caustic AOV is black"
run slab_b slab.json --out slab_b.exr -q --mode bounded --spp 1 --threads 2
expect_ok slab_b
grep -q 'warning: TT: two-bounce tables are not computed yet: no table, so only --mode lighttrace' \
    slab_b.err && pass || fail "bounded on the slab: no TT warning: $(cat slab_b.err)"

# ---- 6. preview, time budget, help ------------------------------------------------------
run preview scene.json --out p.exr --preview p.png -q
expect_ok preview
[[ $(head -c 8 p.png | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] && pass ||
    fail "p.png is not a PNG"
run budget scene.json --out budget.exr -q --time-budget 0.2 --spp 50
expect_ok budget
spp=$(attr budget.exr spp)
((spp >= 1 && spp <= 50)) && pass || fail "time budget: spp $spp"
expect_attr budget.exr time_budget 0.20000000000000001
run verbose scene.json --out verbose.exr --stats --mode bounded
expect_ok verbose
grep -q '^rendered 2 spp in .* (bounded, gamma fixed 50); precompute' verbose.out && pass ||
    fail "summary line missing"
grep -q '^estimator: [0-9]* lookups' verbose.out && pass || fail "--stats line missing"
grep -q '^wrote verbose.exr$' verbose.out && pass || fail "'wrote verbose.exr' missing"
run help --help
((RC == 0)) && grep -q '^Common options:' help.out && grep -q -- '--tile I/N' help.out && pass ||
    fail "--help"

# ---- 7. broken inputs ---------------------------------------------------------------------
# bad NAME STATUS PATTERN ARGS...: expects exit STATUS, PATTERN on stderr, no bad.exr.
bad() {
    local name=$1 status=$2 pattern=$3
    shift 3
    run "$name" "$@"
    if ((RC == status)); then pass; else fail "$name: exit $RC, expected $status"; fi
    if grep -q -- "$pattern" "$name.err"; then pass; else
        fail "$name: stderr lacks '$pattern':"
        sed 's/^/    /' "$name.err" >&2
    fi
    if [[ -e bad.exr ]] || compgen -G "bad.exr.tmp*" >/dev/null; then
        fail "$name: output left behind"
        rm -f bad.exr bad.exr.tmp*
    else pass; fi
}
printf '{"format": "caustics-scene/1",\n  "lights": [}\n' >broken.json
bad missing 1 'nothere.json' nothere.json --out bad.exr -q
bad broken 1 'broken.json:2' broken.json --out bad.exr -q
bad flag 2 "unknown option '--frobnicate'" scene.json --out bad.exr --frobnicate
bad noout 2 '--out OUT.exr is required' scene.json
bad notexr 2 'must name a .exr file' scene.json --out bad.png
bad spp0 2 '--spp expects an integer' scene.json --out bad.exr --spp 0
# --threads: one rule in caustics-render, caustics-bounds and caustics-server.
bad threads0 2 "--threads expects an integer in \[1, 4096\], got '0'" scene.json \
    --out bad.exr --threads 0
bad mode 2 "--mode expects auto, bounded, enumerate or lighttrace, got 'fast'" scene.json \
    --out bad.exr --mode fast
sed 's/"render": {/"render": {"mode": "fast", /' scene.json >scene_badmode.json
bad scene_badmode 1 'render.mode: expected "auto", "bounded", "enumerate" or "lighttrace", got "fast"' \
    scene_badmode.json --out bad.exr -q
bad tile_range 2 "--tile expects I/N with 0 <= I < N <= 999999999, got '3/3'" scene.json --out bad.exr \
    --tile 3/3
bad tile_text 2 "--tile expects I/N" scene.json --out bad.exr --tile half
bad tile_zero 2 "--tile expects I/N" scene.json --out bad.exr --tile 0/0
bad budget0 2 '--time-budget expects a positive number' scene.json --out bad.exr \
    --time-budget 0
bad gammamode 2 '--gamma-mode expected-samples needs --gamma' scene.json --out bad.exr \
    --gamma-mode expected-samples
bad folder 1 'folder nowhere does not exist' scene.json --out nowhere/bad.exr
bad server 1 'require-server' scene.json --out bad.exr -q --server 127.0.0.1:1 \
    --require-server
# --server is HOST:PORT (common/util/host_port.h): a malformed one is a usage error, not a
# silent in-process fallback.
bad server_bogus 2 "--server: 'bogus' is not HOST:PORT" scene.json --out bad.exr -q \
    --server bogus
bad server_port 2 "port 99999 is not in \[1, 65535\]" scene.json --out bad.exr -q \
    --server 127.0.0.1:99999
bad server_noport 2 "missing the :PORT" scene.json --out bad.exr -q --server localhost
bad server_v6 2 "in brackets" scene.json --out bad.exr -q --server ::1:50051
# A failed run keeps an existing output file as it was.
cp bounded.exr keep.exr
run clobber nothere.json --out keep.exr -q
((RC == 1)) && cmp -s keep.exr bounded.exr && pass || fail "a failed run changed keep.exr"

echo "render_cli: $checks checks, $failures failed"
((failures == 0))
