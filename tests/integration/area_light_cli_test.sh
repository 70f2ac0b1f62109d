#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# caustics-render on a tiny scene lit by a quad and a sphere light (issue 13): every mode
# renders without tables ("no table needed"), the caustic layer is non-zero in every mode
# and enumerate's and bounded's are the same estimate (bitwise: no area-light bounds, so
# bounded solves all triangles with P = 1 too); a bad area light exits 1 naming the field;
# caustics-bounds writes no table for area lights and says so.
#
# usage: area_light_cli_test.sh CAUSTICS_RENDER CAUSTICS_IMGDIFF MESH_DIR CAUSTICS_BOUNDS
set -euo pipefail
if [[ $# -ne 4 ]]; then
    echo "usage: $0 CAUSTICS_RENDER CAUSTICS_IMGDIFF MESH_DIR CAUSTICS_BOUNDS" >&2
    exit 2
fi
RENDER=$1
IMGDIFF=$2
MESHES=$(cd "$3" && pwd)
BOUNDS=$4
WORK=$(mktemp -d "${TMPDIR:-/tmp}/area_light_cli.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
export XDG_CACHE_HOME=$WORK/xdg-cache
failures=0
fail() {
    failures=$((failures + 1))
    echo "FAIL: $*" >&2
}

# write_scene OUT.json LIGHTS
write_scene() {
    cat >"$1" <<EOF
{
  "format": "caustics-scene/1",
  "camera": {"eye": [4, 2, 5], "target": [0, -2, 0], "up": [0, 1, 0], "fov_deg": 50,
             "width": 24, "height": 16},
  "lights": $2,
  "materials": {
    "gold":  {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "$MESHES/plane_low.obj", "material": "gold"},
    {"quad": {"origin": [-3, -2.3, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true}
  ],
  "render": {"spp": 2, "seed": 3}
}
EOF
}

write_scene scene.json '[{"type": "quad", "origin": [2.8, 1.2, 4.1], "edge_u": [0.4, 0, -0.3],
  "edge_v": [0.03, -0.5, 0.04], "radiance": [200, 200, 200]},
  {"type": "sphere", "center": [-3, 1, 3], "radius": 0.2, "radiance": [100, 100, 100]}]'
for mode in bounded enumerate lighttrace; do
    if ! "$RENDER" scene.json --out "$mode.exr" --mode "$mode" --threads 2 >"$mode.log" 2>&1; then
        fail "$mode: exit $? ($(tail -3 "$mode.log"))"
        continue
    fi
    if [[ $mode != lighttrace ]] && ! grep -q "no table needed" "$mode.log"; then
        fail "$mode: expected no tables for area lights: $(grep tables "$mode.log")"
    fi
    grep -q "area lights: 2" "$mode.log" || fail "$mode: the summary lists no area lights"
done
if [[ -f bounded.exr && -f enumerate.exr && -f lighttrace.exr ]]; then
    # mean_test (column 4) of the caustic layer: light reaches the floor via the sheet.
    for mode in bounded enumerate lighttrace; do
        mean=$("$IMGDIFF" "$mode.exr" enumerate.exr --layer caustic | cut -d, -f4)
        awk -v m="$mean" 'BEGIN { exit !(m > 0) }' || fail "$mode: caustic mean $mean is not > 0"
    done
    mse=$("$IMGDIFF" bounded.exr enumerate.exr | cut -d, -f3)
    awk -v m="$mse" 'BEGIN { exit !(m == 0) }' ||
        fail "bounded and enumerate differ (mse $mse): both must solve all triangles"
fi

if "$BOUNDS" scene.json --csv bounds.csv -q >bounds.log 2>&1; then
    grep -q "2 area light(s) get no table" bounds.log ||
        fail "caustics-bounds: no area-light warning: $(cat bounds.log)"
    [[ $(wc -l <bounds.csv) == 1 ]] || fail "caustics-bounds: expected only the CSV header"
else
    fail "caustics-bounds on area lights: exit $? ($(cat bounds.log))"
fi

write_scene bad.json '[{"type": "sphere", "center": [0, 1, 0], "radius": -1, "radiance": [1, 1, 1]}]'
set +e
"$RENDER" bad.json --out bad.exr >bad.log 2>&1
rc=$?
set -e
[[ $rc == 1 ]] || fail "negative radius: exit $rc, expected 1"
grep -q "lights\[0\].radius: must be > 0" bad.log || fail "negative radius: $(cat bad.log)"
[[ ! -e bad.exr ]] || fail "negative radius: an output was written"

if ((failures > 0)); then
    echo "$failures check(s) failed" >&2
    exit 1
fi
echo "area_light_cli: all checks passed"
