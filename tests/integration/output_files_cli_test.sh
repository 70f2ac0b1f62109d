#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Outputs never destroy inputs, and a failed run leaves nothing behind (issue 14, defects
# 5 and 6), for caustics-render, caustics-bounds, caustics-cache and caustics-merge:
#   - an output that is the same file as an input or another output (same name, another
#     spelling, a hard link) is a usage error (exit 2) and every file is left unchanged;
#   - an existing output that is not a regular file (a FIFO, a folder) is refused before
#     any work (exit 1) and stays what it was;
#   - an output folder that is not writable is found before any work (exit 1);
#   - when one output of a render cannot be written, none is left behind.
#
# usage: output_files_cli_test.sh RENDER BOUNDS CACHE CACHE_FIXTURE MERGE MESH_DIR
set -euo pipefail
[[ $# -eq 6 ]] || { echo "usage: $0 RENDER BOUNDS CACHE CACHE_FIXTURE MERGE MESH_DIR" >&2; exit 2; }
RENDER=$(realpath "$1")
BOUNDS=$(realpath "$2")
CACHE=$(realpath "$3")
FIXTURE=$(realpath "$4")
MERGE=$(realpath "$5")
MESHES=$(cd "$6" && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/output_files_cli.XXXXXX")
cleanup() {
    chattr -i "$WORK/ro" 2>/dev/null || true
    chmod -R u+w "$WORK" 2>/dev/null || true
    rm -rf "$WORK"
}
trap cleanup EXIT
cd "$WORK"
export XDG_CACHE_HOME=$WORK/xdg-cache
failures=0
checks=0
pass() { checks=$((checks + 1)); }
fail() { checks=$((checks + 1)); failures=$((failures + 1)); echo "FAIL: $*" >&2; }

# The mesh is copied: a failing run must not be able to damage the vendored one.
cp "$MESHES/plane_low.obj" mesh.obj
cat >scene.json <<JSON
{
  "format": "caustics-scene/1",
  "camera": {"eye": [4, 2, 5], "target": [0, -2, 0], "up": [0, 1, 0], "fov_deg": 50,
             "width": 16, "height": 12},
  "lights": [{"type": "point", "position": [3, 1, 4], "intensity": [50, 50, 50]}],
  "materials": {
    "gold":  {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "mesh.obj", "material": "gold"},
    {"quad": {"origin": [-3, -2.3, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"grid_resolution": 8, "alpha": 4, "sigma": 1e-3, "min_box": 1e-3},
  "render": {"spp": 1, "gamma": 50, "seed": 3}
}
JSON
cp scene.json scene.exr  # a scene whose name ends in .exr, for --out
DB=$WORK/cache.db
"$FIXTURE" scene.json "$DB" >fixture.txt || { echo "FAIL: cache fixture" >&2; exit 1; }
KEY=$(awk '/^stored/ {print $2; exit}' fixture.txt)
[[ -n $KEY ]] || { echo "FAIL: the fixture stored no table" >&2; exit 1; }
for i in 0 1; do "$RENDER" scene.json -q --tile $i/2 --out part$i.exr; done
sums() { sha256sum scene.json scene.exr mesh.obj "$DB" part0.exr part1.exr; }
sums >sums.before

# expect NAME RC TEXT TOOL ARGS...: TOOL exits RC and says TEXT on stderr.
expect() {
    local name=$1 want=$2 text=$3 tool=$4
    shift 4
    local rc=0
    "$tool" "$@" >"$name.out" 2>"$name.err" || rc=$?
    ((rc == want)) && pass || fail "$name: exit $rc, expected $want: $(head -c 300 "$name.err")"
    grep -qF -- "$text" "$name.err" && pass ||
        fail "$name: stderr lacks '$text': $(head -c 300 "$name.err")"
}
# absent NAME FILE...: none of the files (nor a temporary of theirs) exists.
absent() {
    local name=$1 f
    shift
    for f in "$@"; do
        if compgen -G "$f*" >/dev/null; then fail "$name: $f (or a temporary) was left"; else pass; fi
    done
}

# ---- defect 5: an output that is an input or another output ---------------------------
ln "$DB" hardlink.db
expect cache_csv_is_db 2 "is the same file as --db" "$CACHE" --db "$DB" export "$KEY" --csv "$DB"
expect cache_csv_hardlink 2 "is the same file as --db" \
    "$CACHE" --db "$DB" export "$KEY" --csv hardlink.db
expect bounds_csv_is_scene 2 "is the same file as the scene" "$BOUNDS" scene.json -q --csv scene.json
ln -s mesh.obj mesh_link.obj
expect bounds_csv_is_mesh 2 "--csv mesh_link.obj is the same file as the mesh of objects[0]" \
    "$BOUNDS" scene.json -q --csv mesh_link.obj
mkdir sub
expect render_preview_is_out 2 "--preview ./sub/../same.exr is the same file as --out same.exr" \
    "$RENDER" scene.json -q --out same.exr --preview ./sub/../same.exr
absent render_preview_is_out same.exr
expect render_out_is_db 2 "--out $WORK/db.exr is the same file as --cache-db" \
    "$RENDER" scene.json -q --out "$WORK/db.exr" --cache-db db.exr
absent render_out_is_db db.exr
expect render_record_is_scene 2 "--record-solves scene.json is the same file as the scene" \
    "$RENDER" scene.json -q --out rec.exr --record-solves scene.json
absent render_record_is_scene rec.exr
expect render_out_is_scene 2 "is the same file as the scene" "$RENDER" scene.exr -q --out scene.exr
expect merge_out_is_part 2 "--out part1.exr is the same file as part part1.exr" \
    "$MERGE" --out part1.exr part0.exr part1.exr
sums >sums.after
cmp -s sums.before sums.after && pass || fail "an input changed: $(diff sums.before sums.after)"

# ---- defect 5: only regular files are replaced --------------------------------------------
mkfifo fifo.exr fifo.csv
mkdir folder.exr
expect render_out_fifo 1 "--out fifo.exr: it exists and is a FIFO" \
    "$RENDER" scene.json -q --out fifo.exr
expect render_out_folder 1 "--out folder.exr: it exists and is a folder" \
    "$RENDER" scene.json -q --out folder.exr
expect bounds_csv_fifo 1 "--csv fifo.csv: it exists and is a FIFO" \
    "$BOUNDS" scene.json -q --csv fifo.csv
expect merge_out_fifo 1 "--out fifo.exr: it exists and is a FIFO" \
    "$MERGE" --out fifo.exr part0.exr part1.exr
[[ -p fifo.exr && -p fifo.csv && -d folder.exr ]] && pass || fail "a FIFO or folder was replaced"
if mknod null.exr c 1 3 2>/dev/null; then  # a device named *.exr (needs root)
    expect render_out_device 1 "--out null.exr: it exists and is a device" \
        "$RENDER" scene.json -q --out null.exr
    [[ -c null.exr ]] && pass || fail "the device null.exr was replaced"
fi

# ---- defect 6: nothing is left behind ---------------------------------------------------
mkdir adir
expect preview_is_folder 1 "--preview adir: it exists and is a folder" \
    "$RENDER" scene.json -q --out left.exr --preview adir
absent preview_is_folder left.exr
# A preview whose temporary name is too long fails after the render: the EXR written
# before it must not stay (all outputs are renamed together).
long=$(printf 'p%.0s' {1..248}).png
expect preview_fails_late 1 "cannot write '$long'" \
    "$RENDER" scene.json -q --out late.exr --preview "$long"
absent preview_fails_late late.exr "$long"
# An output folder that is not writable is found before the tables or the render.
mkdir ro
if [[ $(id -u) -eq 0 ]]; then chattr +i ro 2>/dev/null || true; else chmod a-w ro; fi
if touch ro/probe 2>/dev/null; then
    rm -f ro/probe
    echo "SKIP: cannot make a folder unwritable here (root without chattr)" >&2
else
    expect render_ro 1 "--out ro/x.exr: folder ro is not writable" "$RENDER" scene.json --out ro/x.exr
    grep -q "^tables:" render_ro.out && fail "render_ro: tables were acquired first" || pass
    expect render_ro_preview 1 "--preview ro/x.png: folder ro is not writable" \
        "$RENDER" scene.json -q --out fine.exr --preview ro/x.png
    absent render_ro_preview fine.exr
    expect bounds_ro 1 "--csv ro/x.csv: folder ro is not writable" "$BOUNDS" scene.json --csv ro/x.csv
    grep -q "^wrote" bounds_ro.out && fail "bounds_ro: wrote something" || pass
    expect cache_ro 1 "--csv ro/x.csv: folder ro is not writable" \
        "$CACHE" --db "$DB" export "$KEY" --csv ro/x.csv
    expect merge_ro 1 "--out ro/x.exr: folder ro is not writable" \
        "$MERGE" --out ro/x.exr part0.exr part1.exr
fi
expect render_no_folder 1 "--out nowhere/x.exr: folder nowhere does not exist" \
    "$RENDER" scene.json -q --out nowhere/x.exr
touch afile
expect render_folder_is_file 1 "--out afile/x.exr: afile is not a folder (it is a file)" \
    "$RENDER" scene.json -q --out afile/x.exr

# No message carries a stale errno ("rename failed: Success").
if grep -l "Success" ./*.err >/dev/null 2>&1; then fail "a message says Success: $(grep -h Success ./*.err)"; else pass; fi

# ---- the checks let ordinary runs through ---------------------------------------------
"$RENDER" scene.json -q --out ok.exr --preview ok.png && [[ -f ok.exr && -f ok.png ]] && pass ||
    fail "a plain render with a preview failed"
"$MERGE" --out frame.exr part0.exr part1.exr >/dev/null && pass || fail "a plain merge failed"
"$CACHE" --db "$DB" export "$KEY" --csv export.csv >/dev/null && pass || fail "a plain export failed"

echo "output_files_cli: $checks checks, $failures failed"
((failures == 0))
