#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# caustics-merge: the N tile parts of one render sum to the whole image (RGB, caustic and
# variance layers, every value equal: each pixel is in exactly one part), the merged
# attributes say tile 0/1; an incomplete set, a repeated tile or parts of different
# renders are refused (exit 1, a message, no output file).
#
# usage: merge_cli_test.sh CAUSTICS_RENDER CAUSTICS_MERGE CAUSTICS_IMGDIFF MESH_DIR
set -euo pipefail
[[ $# -eq 4 ]] || { echo "usage: $0 CAUSTICS_RENDER CAUSTICS_MERGE CAUSTICS_IMGDIFF MESH_DIR" >&2; exit 2; }
RENDER=$(realpath "$1")
MERGE=$(realpath "$2")
IMGDIFF=$(realpath "$3")
MESHES=$(cd "$4" && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/merge_cli.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
export XDG_CACHE_HOME=$WORK/xdg-cache
failures=0
checks=0
pass() { checks=$((checks + 1)); }
fail() { checks=$((checks + 1)); failures=$((failures + 1)); echo "FAIL: $*" >&2; }

cat >scene.json <<JSON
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
     "material": "floor", "receiver": true}
  ],
  "caustics": {"grid_resolution": 16, "alpha": 4, "sigma": 1e-3, "min_box": 1e-3},
  "render": {"spp": 2, "gamma": 50, "seed": 3}
}
JSON

"$RENDER" scene.json --out whole.exr -q --threads 2
for i in 0 1 2; do "$RENDER" scene.json --out part$i.exr -q --tile $i/3; done
"$RENDER" scene.json --out other.exr -q --tile 1/3 --seed 4

"$MERGE" --out frame.exr part2.exr part0.exr part1.exr >merge.out && pass || fail "merge failed"
for layer in "" caustic variance; do
    mse=$("$IMGDIFF" frame.exr whole.exr ${layer:+--layer $layer} | cut -d, -f3)
    [[ $mse == 0 ]] && pass || fail "merged ${layer:-RGB} differs from the whole render (MSE $mse)"
done
"$IMGDIFF" --attributes frame.exr | grep -qx 'tile=0/1' && pass || fail "merged tile attribute"
"$IMGDIFF" --attributes frame.exr | grep -qx 'merged_parts=3' && pass || fail "merged_parts"

# refused_merge NAME EXPECTED_TEXT PARTS...: exit 1, the message, no output file.
refused_merge() {
    local name=$1 text=$2
    shift 2
    local rc=0
    "$MERGE" --out "$name.exr" "$@" >"$name.out" 2>"$name.err" || rc=$?
    ((rc == 1)) && pass || fail "$name: exit $rc, expected 1"
    grep -q "$text" "$name.err" && pass || fail "$name: message lacks '$text': $(cat "$name.err")"
    [[ ! -e $name.exr ]] && pass || fail "$name: an output file was left"
}
refused_merge incomplete "part of 3 tiles" part0.exr part1.exr
refused_merge repeated "repeated" part0.exr part1.exr part1.exr
refused_merge mixed "seed" part0.exr other.exr part2.exr
refused_merge missing "absent.exr" part0.exr absent.exr part2.exr
rc=0; "$MERGE" part0.exr 2>/dev/null || rc=$?
((rc == 2)) && pass || fail "no --out: exit $rc, expected 2"

echo "merge_cli: $checks checks, $failures failed"
((failures == 0))
