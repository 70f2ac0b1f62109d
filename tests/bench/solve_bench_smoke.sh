#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Smoke test of caustics-render --record-solves + caustics-solve-bench (issue 10): a tiny
# render with a gold sheet (R) and a glass ball (T) records every solve of every lookup;
# the replay must make as many solves and find as many paths as the render's --stats
# reported; foreign and truncated record files are refused. No timing is checked.
#
# usage: solve_bench_smoke.sh CAUSTICS_RENDER CAUSTICS_SOLVE_BENCH MESH_DIR
set -euo pipefail
[[ $# -eq 3 ]] || { echo "usage: $0 CAUSTICS_RENDER CAUSTICS_SOLVE_BENCH MESH_DIR" >&2; exit 2; }
RENDER=$1
BENCH=$2
[[ $RENDER == /* ]] || RENDER=$PWD/$RENDER
[[ $BENCH == /* ]] || BENCH=$PWD/$BENCH
MESHES=$(cd "$3" && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/solve_bench.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
export XDG_CACHE_HOME=$WORK/xdg-cache
cat >scene.json <<EOF
{
  "format": "caustics-scene/1",
  "camera": {"eye": [4, 2, 5], "target": [0, -2, 0], "up": [0, 1, 0], "fov_deg": 50,
             "width": 32, "height": 24},
  "lights": [{"type": "point", "position": [3, 1, 4], "intensity": [50, 50, 50]}],
  "materials": {
    "gold":  {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "glass": {"type": "dielectric", "ior": 1.5},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "$MESHES/plane_low.obj", "material": "gold"},
    {"mesh": "$MESHES/ball80.obj", "material": "glass",
     "transform": {"scale": 0.4, "translate": [1.5, -1.2, 1.5]}},
    {"quad": {"origin": [-3, -2.3, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": ["R", "T"], "grid_resolution": 16, "alpha": 4, "sigma": 1e-3,
               "min_box": 1e-3},
  "render": {"spp": 1, "gamma": 100, "seed": 1}
}
EOF
"$RENDER" scene.json --out out.exr --threads 2 --stats --record-solves solves.bin \
  --record-lookups 1000000 >render.txt
cat render.txt
read -r lookups solved found < <(sed -n \
  's/^estimator: \([0-9]*\) lookups, \([0-9]*\) tuples solved, \([0-9]*\) paths found.*/\1 \2 \3/p' \
  render.txt)
[[ -n ${found:-} && $solved -gt 0 ]] || { echo "FAIL: no solves in the render's --stats" >&2; exit 1; }
"$BENCH" solves.bin --repeat 1 >bench.txt
cat bench.txt
grep -q "^solves.bin: $solved solves of $lookups lookups" bench.txt ||
  { echo "FAIL: the record file does not hold the render's $solved solves / $lookups lookups" >&2; exit 1; }
replayed=$(awk '/paths found$/ {s += $(NF-2)} END {print s + 0}' bench.txt)
[[ $replayed -eq $found ]] ||
  { echo "FAIL: the replay found $replayed paths, the render $found" >&2; exit 1; }
grep -q "^R " bench.txt && grep -q "^T " bench.txt ||
  { echo "FAIL: both chains expected in the bench output" >&2; exit 1; }
echo "not a record file" >foreign.bin
if "$BENCH" foreign.bin 2>err.txt; then echo "FAIL: foreign file accepted" >&2; exit 1; fi
grep -q "not a solve record file" err.txt || { cat err.txt; echo "FAIL: message" >&2; exit 1; }
head -c 200 solves.bin >short.bin
if "$BENCH" short.bin 2>err.txt; then echo "FAIL: truncated file accepted" >&2; exit 1; fi
grep -q "truncated" err.txt || { cat err.txt; echo "FAIL: message" >&2; exit 1; }
echo "solve_bench_smoke: ok ($solved solves, $found paths, replay equal)"
