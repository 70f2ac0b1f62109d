#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Sizes the user controls have stated limits, checked before any work (issue 14, defect
# 4), and error messages say what is wrong, quoting user text only as a short escaped
# excerpt (defect 10). caustics-render, caustics-bounds, caustics-cache, caustics-merge.
#
# usage: limits_messages_cli_test.sh RENDER BOUNDS CACHE MERGE MESH_DIR
set -euo pipefail
[[ $# -eq 5 ]] || { echo "usage: $0 RENDER BOUNDS CACHE MERGE MESH_DIR" >&2; exit 2; }
RENDER=$(realpath "$1")
BOUNDS=$(realpath "$2")
CACHE=$(realpath "$3")
MERGE=$(realpath "$4")
MESHES=$(cd "$5" && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/limits_messages_cli.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
export XDG_CACHE_HOME=$WORK/xdg-cache
failures=0
checks=0
pass() { checks=$((checks + 1)); }
fail() { checks=$((checks + 1)); failures=$((failures + 1)); echo "FAIL: $*" >&2; }

# scene OUT CAMERA CAUSTICS TRANSFORM RENDER: a gold plane over a floor receiver.
scene() {
    cat >"$1" <<JSON
{
  "format": "caustics-scene/1",
  "camera": {"eye": [4, 2, 5], "target": [0, -2, 0], "up": [0, 1, 0], "fov_deg": 50, $2},
  "lights": [{"type": "point", "position": [3, 1, 4], "intensity": [50, 50, 50]}],
  "materials": {
    "gold":  {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "${MESH:-$MESHES/plane_low.obj}", "material": "gold"$4},
    {"quad": {"origin": [-3, -2.3, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"alpha": 4, "sigma": 1e-3, "min_box": 1e-3, $3},
  "render": {"spp": 1, "gamma": 50, $5}
}
JSON
}
scene ok.json '"width": 8, "height": 6' '"grid_resolution": 8' '' '"seed": 3'

# expect NAME RC TEXT TOOL ARGS...: TOOL exits RC, its stderr has TEXT and is short (no
# whole input echoed) and free of raw control bytes.
expect() {
    local name=$1 want=$2 text=$3 tool=$4
    shift 4
    local rc=0
    "$tool" "$@" >"$name.out" 2>"$name.err" || rc=$?
    ((rc == want)) && pass || fail "$name: exit $rc, expected $want: $(head -c 300 "$name.err")"
    grep -qF -- "$text" "$name.err" && pass ||
        fail "$name: stderr lacks '$text': $(head -c 300 "$name.err" | cat -v)"
    local size
    size=$(stat -c %s "$name.err")
    ((size < 1000)) && pass || fail "$name: stderr is $size bytes: $(head -c 200 "$name.err" | cat -v)"
    LC_ALL=C grep -qP '[\x00-\x08\x0b-\x1f\x7f]' "$name.err" &&
        fail "$name: raw control bytes on stderr: $(head -c 200 "$name.err" | cat -v)" || pass
}

# ---- defect 4: limits, before any work ------------------------------------------------
scene huge_camera.json '"width": 65536, "height": 65536' '"grid_resolution": 8' '' '"seed": 3'
expect camera_limit_bounds 1 \
    "camera: width x height = 65536 x 65536 = 4294967296 pixels exceeds the limit of 33554432" \
    "$BOUNDS" huge_camera.json --analyze
expect camera_limit_render 1 "exceeds the limit of 33554432" \
    "$RENDER" huge_camera.json -q --out huge.exr
scene wide.json '"width": 65536, "height": 512' '"grid_resolution": 8' '' '"seed": 3'
"$BOUNDS" wide.json --analyze >/dev/null && pass || fail "65536 x 512 (2^25 pixels) is refused"
expect photons_limit 2 "--photons expects an integer in [1, 17592186044416], got '99999999999999'" \
    "$RENDER" ok.json -q --mode lighttrace --out p.exr --photons 99999999999999
scene big_grid.json '"width": 8, "height": 6' '"grid_resolution": 16384' '' '"seed": 3'
expect map_cells_limit 1 "--irradiance-map needs 1 receiver(s) x 16384^2 = 268435456 cells" \
    "$RENDER" big_grid.json -q --mode lighttrace --irradiance-map --out m.exr
# 17 lights x 1 receiver x 4096^2 cells: over the 2^28 table cells (2 GiB of offsets).
python3 - <<'PY'
import json
s = json.load(open("ok.json"))
s["lights"] = [{"type": "point", "position": [1, 3, 1 + k / 10], "intensity": [1, 1, 1]}
               for k in range(17)]
s["caustics"]["grid_resolution"] = 4096
json.dump(s, open("many_tables.json", "w"))
PY
expect table_cells_bounds 1 "caustics.grid_resolution: 17 tables (chains x 17 lights x 1 receivers) x 4096^2 = 285212672 cells exceed the limit of 268435456" \
    "$BOUNDS" many_tables.json -q --csv t.csv
expect table_cells_render 1 "cells exceed the limit of 268435456" \
    "$RENDER" many_tables.json -q --out t.exr
[[ ! -e huge.exr && ! -e p.exr && ! -e m.exr && ! -e t.csv && ! -e t.exr ]] && pass || fail "a refused render left a file"
"$RENDER" --help >help.txt
for limit in "1 to 16777216" "1 to 17592186044416" "0 <= I < N <= 999999999" \
    "0 to 18446744073709551615" "at most 2^25 cells"; do
    grep -qF -- "$limit" help.txt && pass || fail "--help does not state '$limit'"
done

# ---- defect 10: messages ----------------------------------------------------------------
ln -s loop_b.json loop_a.json
ln -s loop_a.json loop_b.json
expect scene_symlink_loop 1 "Too many levels of symbolic links" "$BOUNDS" loop_a.json --analyze
ln -s loop_b.obj loop_a.obj
ln -s loop_a.obj loop_b.obj
MESH=loop_a.obj scene mesh_loop.json '"width": 8, "height": 6' '"grid_resolution": 8' '' '"seed": 3'
expect mesh_symlink_loop 1 "Too many levels of symbolic links" "$BOUNDS" mesh_loop.json --analyze
ln -s loop_b.exr loop_a.exr
ln -s loop_a.exr loop_b.exr
expect part_symlink_loop 1 "Too many levels of symbolic links" "$MERGE" --out f.exr loop_a.exr
mkdir token_dir db_dir
expect token_dir 1 "token_dir: cannot read the token file: it is a folder" \
    "$CACHE" --server 127.0.0.1:1 --token-file token_dir ls
expect db_dir 1 "db_dir: cannot open: it is a folder" "$CACHE" --db db_dir ls
scene huge_scale.json '"width": 8, "height": 6' '"grid_resolution": 8' \
    ', "transform": {"scale": 1e200}' '"seed": 3'
expect huge_scale 1 "objects[0].transform.scale: scale factors must have a magnitude in [1e-100, 1e+100]" \
    "$BOUNDS" huge_scale.json --analyze
expect tile_limits 2 "--tile expects I/N with 0 <= I < N <= 999999999, got '3/3'" \
    "$RENDER" ok.json -q --out t.exr --tile 3/3
scene negative_seed.json '"width": 8, "height": 6' '"grid_resolution": 8' '' '"seed": -5'
expect seed_negative 1 "render.seed: must be an integer in [0, 18446744073709551615] (got -5, negative)" \
    "$BOUNDS" negative_seed.json --analyze
scene negative_grid.json '"width": 8, "height": 6' '"grid_resolution": -5' '' '"seed": 3'
expect grid_negative 1 "caustics.grid_resolution: must be an integer in [1, 16384] (got -5, negative)" \
    "$BOUNDS" negative_grid.json --analyze
expect seed_flag_negative 2 "--seed expects an integer in [0, 18446744073709551615], got '-5' (negative)" \
    "$RENDER" ok.json -q --out s.exr --seed -5
expect spp_negative 2 "--spp expects an integer in [1, 16777216], got '-5' (negative)" \
    "$RENDER" ok.json -q --out s.exr --spp -5
# A 50 MB string, whole and unterminated, is quoted as a short excerpt.
python3 - <<'PY'
big = "x" * (50 << 20)
head = '{"format": "caustics-scene/1", "lights": [], "materials": {}, "objects": [], '
open("long_format.json", "w").write('{"format": "' + big + '"}')
open("long_key.json", "w").write(head + '"' + big + '": 1}')
open("unterminated.json", "w").write('{"format": "' + big)
PY
expect long_format 1 'unsupported format "xxxxxxxx' "$BOUNDS" long_format.json --analyze
expect long_format_size 1 "... (52428800 bytes)" "$BOUNDS" long_format.json --analyze
expect long_key 1 "... (52428800 bytes)" "$BOUNDS" long_key.json --analyze
expect unterminated 1 "malformed JSON" "$BOUNDS" unterminated.json --analyze
# Binary garbage in an OBJ (terminal escape sequences) is escaped, not printed.
printf 'v 1 2 \x1b[2J\x1b]0;pwned\x07\xff\xfe\n' >garbage.obj
MESH=garbage.obj scene garbage.json '"width": 8, "height": 6' '"grid_resolution": 8' '' '"seed": 3'
expect garbage_obj 1 'garbage.obj:1: vertex: "\x1b[2J\x1b]0;pwned\x07\xff\xfe" is not a number' \
    "$BOUNDS" garbage.json --analyze
expect option_escape 2 "unknown option '--\\x1b[2J'" "$RENDER" ok.json "--$(printf '\x1b')[2J"

echo "limits_messages_cli: $checks checks, $failures failed"
((failures == 0))
