#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""What accuracy costs in time: the benchmark harness of issue 6.

Drives the real tools (caustics-render, caustics-bounds-bench, caustics-imgdiff) on one
scene and writes CSV files plus PNG plots into --out:

  convergence.csv/.png  relMSE vs render time for bounded, enumerate, lighttrace and
                        auto (equal-time points; spread over seeds; --modes picks)
  gamma.csv/.png        relMSE vs gamma at a fixed time budget
  bounds.csv/.png       precompute time vs bound tightness (median, p99 of bound/true),
                        entries, table bytes and the resulting render error, for sweeps of
                        alpha, sigma, min box and grid resolution
  scaling.csv/.png      precompute time, table size and render time vs triangle count

Every error is relMSE against one long `enumerate` render (the reference), computed by
caustics-imgdiff on the RGB image and on the `caustic` AOV. Times are wall seconds of the
render as the renderer reports them (precompute reported separately). Uses only Debian's
python3-numpy and python3-matplotlib. --quick runs a tiny version (the CI smoke test: it
checks that the harness works, not timings).
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

MODES = ("bounded", "enumerate", "lighttrace", "auto")
BENCH_COLUMNS = ("scene", "mode", "threads", "seconds", "ms_per_triangle",
                 "nodes_per_triangle", "us_per_node", "entries", "median", "p99",
                 "samples", "unbounded", "missing", "triangles")


def run(cmd, **kw):
    """Runs cmd, returns (wall seconds, stdout); raises with stderr on failure."""
    start = time.monotonic()
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed ({proc.returncode}):\n"
                           f"{proc.stderr[-2000:]}")
    return time.monotonic() - start, proc.stdout


class Tools:
    def __init__(self, build, threads, cache_db, reuse=False):
        self.build = Path(build)
        self.reuse = reuse
        self.cache_db = cache_db
        self.threads = threads
        self.render_bin = self.build / "client" / "caustics-render"
        self.bench_bin = self.build / "tests" / "bench" / "caustics-bounds-bench"
        self.diff_bin = self.build / "tests" / "bench" / "caustics-imgdiff"
        for tool in (self.render_bin, self.bench_bin, self.diff_bin):
            if not tool.exists():
                sys.exit(f"accuracy_time.py: {tool} not found (build first)")

    def render(self, scene, out, mode, seed, spp=None, budget=None, gamma=None,
               extra=()):
        if self.reuse and Path(out).exists():  # resume: an earlier run's render
            return self.attributes(out)
        cmd = [self.render_bin, scene, "--out", out, "--mode", mode, "--seed", seed,
               "--threads", self.threads, "--cache-db", self.cache_db, "-q", *extra]
        if spp is not None:
            cmd += ["--spp", spp]
        if budget is not None:
            cmd += ["--time-budget", budget]
        if gamma is not None:
            cmd += ["--gamma", gamma]
        wall, _ = run(cmd)
        attrs = self.attributes(out)
        attrs["wall_seconds"] = wall
        return attrs

    def attributes(self, exr):
        _, text = run([self.diff_bin, "--attributes", exr])
        attrs = {}
        for line in text.splitlines():
            name, _, value = line.partition("=")
            try:
                attrs[name] = float(value)
            except ValueError:
                attrs[name] = value
        return attrs

    def relmse(self, test, ref, layer=None):
        cmd = [self.diff_bin, test, ref] + (["--layer", layer] if layer else [])
        _, text = run(cmd)
        return [float(x) for x in text.strip().split(",")]

    def bounds_bench(self, scene, samples):
        out = Path(scene).with_suffix(".bench.csv")
        out.unlink(missing_ok=True)
        run([self.bench_bin, scene, "--samples", samples, "--modes", "sum",
             "--threads", self.threads, "--csv", out])
        with open(out) as f:  # caustics-bounds-bench --csv columns (no header)
            return list(csv.DictReader(f, fieldnames=BENCH_COLUMNS))[-1]


def attr(attrs, *names, default=float("nan")):
    """The first of `names` present in the EXR attributes (render tools may rename)."""
    for name in names:
        if name in attrs:
            return attrs[name]
    return default


def write_scene(base_scene, work, name, caustics=None, mesh=None, render=None, size=None):
    """Writes a variant of base_scene into work/ with absolute mesh paths (and, with
    size = (w, h), another image size)."""
    base = Path(base_scene).resolve()
    doc = json.loads(base.read_text())
    if size:
        doc.setdefault("camera", {}).update({"width": size[0], "height": size[1]})
    for obj in doc["objects"]:
        if "mesh" in obj:
            obj["mesh"] = str(Path(mesh).resolve() if mesh else (base.parent / obj["mesh"]).resolve())
    doc.setdefault("caustics", {}).update(caustics or {})
    doc.setdefault("render", {}).update(render or {})
    path = Path(work) / f"{name}.json"
    path.write_text(json.dumps(doc, indent=1))
    return path


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        writer.writerows(rows)


def subdivide_obj(src, dst):
    """Midpoint 1-to-4 subdivision of a triangle OBJ (normals interpolated, normalized)."""
    verts, norms, faces = [], [], []
    for line in Path(src).read_text().splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            verts.append(np.array([float(x) for x in parts[1:4]]))
        elif parts[0] == "vn":
            norms.append(np.array([float(x) for x in parts[1:4]]))
        elif parts[0] == "f":
            corners = []
            for token in parts[1:]:
                idx = token.split("/")
                vi = int(idx[0]) - 1
                ni = int(idx[2]) - 1 if len(idx) > 2 and idx[2] else None
                corners.append((vi, ni))
            for k in range(1, len(corners) - 1):  # fan triangulation (CONTRACT.md)
                faces.append((corners[0], corners[k], corners[k + 1]))
    out = []
    for tri in faces:
        p = [verts[c[0]] for c in tri]
        n = [norms[c[1]] if c[1] is not None else None for c in tri]
        if any(x is None for x in n):
            g = np.cross(p[1] - p[0], p[2] - p[0])
            n = [g / np.linalg.norm(g)] * 3
        mp = [(p[0] + p[1]) / 2, (p[1] + p[2]) / 2, (p[2] + p[0]) / 2]
        mn = [(n[0] + n[1]), (n[1] + n[2]), (n[2] + n[0])]
        mn = [m / np.linalg.norm(m) for m in mn]
        for a, b, c in (((p[0], n[0]), (mp[0], mn[0]), (mp[2], mn[2])),
                        ((mp[0], mn[0]), (p[1], n[1]), (mp[1], mn[1])),
                        ((mp[2], mn[2]), (mp[1], mn[1]), (p[2], n[2])),
                        ((mp[0], mn[0]), (mp[1], mn[1]), (mp[2], mn[2]))):
            out.append((a, b, c))
    with open(dst, "w") as f:
        for k, tri in enumerate(out):
            for pos, nrm in tri:
                f.write("v %.9f %.9f %.9f\nvn %.9f %.9f %.9f\n" % (*pos, *nrm))
            b = 3 * k
            f.write("f %d//%d %d//%d %d//%d\n" % (b + 1, b + 1, b + 2, b + 2, b + 3, b + 3))
    return len(out)


def errors(tools, out, ref):
    full = tools.relmse(out, ref)
    caustic = tools.relmse(out, ref, layer="caustic")
    return {"relmse": full[0], "relmse_trimmed": full[1],
            "relmse_caustic": caustic[0], "relmse_caustic_trimmed": caustic[1],
            "reference_noise": full[6]}


def convergence(tools, scene, ref, work, budgets, seeds, modes=MODES, lt_ref=None):
    """Equal-time renders of each mode; with lt_ref (a long lighttrace render), the
    caustic AOV's relMSE against it too (relmse_caustic_lt: a reference without the
    enumerate reference's noise on the directly seen caustic)."""
    rows = []
    for mode in modes:
        for budget in budgets:
            for seed in seeds:
                out = work / f"conv_{mode}_{budget}_{seed}.exr"
                attrs = tools.render(scene, out, mode, seed, budget=budget)
                rows.append({"mode": mode, "budget_s": budget, "seed": seed,
                             "spp": attr(attrs, "spp"),
                             "render_s": attr(attrs, "render_seconds"),
                             "precompute_s": attr(attrs, "precompute_seconds"),
                             **errors(tools, out, ref)})
                if lt_ref is not None:
                    rows[-1]["relmse_caustic_lt"] = tools.relmse(out, lt_ref, layer="caustic")[0]
                print(f"  {mode:10s} {budget:6g} s seed {seed}: relMSE "
                      f"{rows[-1]['relmse']:.4g} (caustic {rows[-1]['relmse_caustic']:.4g})",
                      flush=True)
    return rows


def gamma_sweep(tools, scene, ref, work, gammas, budget, seeds):
    rows = []
    for gamma in gammas:
        for seed in seeds:
            out = work / f"gamma_{gamma}_{seed}.exr"
            attrs = tools.render(scene, out, "bounded", seed, budget=budget, gamma=gamma)
            rows.append({"gamma": gamma, "budget_s": budget, "seed": seed,
                         "spp": attr(attrs, "spp"),
                         "render_s": attr(attrs, "render_seconds"),
                         **errors(tools, out, ref)})
            print(f"  gamma {gamma:8g} seed {seed}: spp {rows[-1]['spp']}, relMSE "
                  f"{rows[-1]['relmse_caustic']:.4g}", flush=True)
    return rows


def bounds_sweep(tools, base_scene, ref, work, sweeps, spp, seeds, samples):
    rows = []
    for param, values in sweeps.items():
        for value in values:
            name = f"bounds_{param}_{value}"
            scene = write_scene(base_scene, work, name, caustics={param: value})
            bench = tools.bounds_bench(scene, samples)
            errs = []
            render_s = []
            for seed in seeds:
                out = work / f"{name}_{seed}.exr"
                attrs = tools.render(scene, out, "bounded", seed, spp=spp)
                render_s.append(attr(attrs, "render_seconds"))
                errs.append(errors(tools, out, ref)["relmse_caustic"])
            rows.append({"param": param, "value": value,
                         "precompute_s": float(bench["seconds"]),
                         "entries": int(bench["entries"]),
                         "entry_bytes": 8 * int(bench["entries"]),
                         "bound_over_true_median": float(bench["median"]),
                         "bound_over_true_p99": float(bench["p99"]),
                         "spp": spp, "render_s": float(np.mean(render_s)),
                         "relmse_caustic": float(np.mean(errs)),
                         "relmse_caustic_std": float(np.std(errs))})
            print(f"  {param}={value}: precompute {rows[-1]['precompute_s']:.2f} s, p99 "
                  f"{rows[-1]['bound_over_true_p99']:.3g}, relMSE {rows[-1]['relmse_caustic']:.4g}",
                  flush=True)
    return rows


def scaling(tools, base_scene, work, meshes, spp, samples):
    rows = []
    for mesh in meshes:
        name = f"scaling_{Path(mesh).stem}"
        scene = write_scene(base_scene, work, name, mesh=mesh)
        bench = tools.bounds_bench(scene, samples)
        out = work / f"{name}.exr"
        attrs = tools.render(scene, out, "bounded", 1, spp=spp)
        rows.append({"mesh": Path(mesh).stem, "triangles": int(bench["triangles"]),
                     "precompute_s": float(bench["seconds"]),
                     "entries": int(bench["entries"]), "entry_bytes": 8 * int(bench["entries"]),
                     "spp": spp, "render_s": attr(attrs, "render_seconds")})
        print(f"  {rows[-1]['mesh']}: {rows[-1]['triangles']} triangles, precompute "
              f"{rows[-1]['precompute_s']:.2f} s, render {rows[-1]['render_s']}", flush=True)
    return rows


def main():
    here = Path(__file__).resolve().parent
    root = here.parent.parent
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build", default=root / "build", help="build directory")
    parser.add_argument("--scene", default=root / "examples" / "plane" / "scene.json")
    parser.add_argument("--out", default=root / "docs" / "perf", help="CSV + PNG folder")
    parser.add_argument("--work", default=None, help="scratch folder (default OUT/work)")
    parser.add_argument("--threads", type=int, default=os.cpu_count())
    parser.add_argument("--ref-seconds", type=float, default=600)
    parser.add_argument("--budgets", default="2,5,10,30", help="seconds, comma separated")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--only", default="convergence,gamma,bounds,scaling")
    parser.add_argument("--modes", default=",".join(MODES),
                        help="convergence: modes, comma separated (default all four)")
    parser.add_argument("--lighttrace-ref-seconds", type=float, default=0,
                        help="convergence: also a lighttrace reference of this length for "
                             "the caustic AOV (relmse_caustic_lt; 0: none)")
    parser.add_argument("--size", default=None, help="image size WxH (default: the scene's)")
    parser.add_argument("--mesh", default=None, help="replace the scene's specular mesh")
    parser.add_argument("--quick", action="store_true", help="tiny CI smoke version")
    parser.add_argument("--reuse", action="store_true",
                        help="keep renders already in the work folder (resume, re-plot)")
    parser.add_argument("--meshes", default=root / "tests" / "data" / "meshes",
                        help="folder of the test meshes (default: tests/data/meshes)")
    args = parser.parse_args()

    out = Path(args.out)
    work = Path(args.work) if args.work else out / "work"
    work.mkdir(parents=True, exist_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    tools = Tools(args.build, args.threads, work / "cache.db", reuse=args.reuse)
    only = set(args.only.split(","))
    budgets = [float(b) for b in args.budgets.split(",")]
    seeds = list(range(1, args.seeds + 1))
    spp, samples = 2, 20000
    gammas = [1, 10, 100, 1000, 10000]
    sweeps = {"alpha": [1.5, 2.0, 4.0, 8.0], "sigma": [1e-5, 1e-4, 1e-3, 1e-2],
              "min_box": [1e-5, 1e-4, 1e-3, 1e-2], "grid_resolution": [128, 256, 512, 1024]}
    meshes_dir = Path(args.meshes)
    meshes = [meshes_dir / f"{m}.obj" for m in ("plane_low", "plane", "plane1k", "plane7k")]
    size = tuple(int(v) for v in args.size.split("x")) if args.size else None
    scene = write_scene(args.scene, work, "base", size=size, mesh=args.mesh)
    if args.quick:  # the smoke test: every stage once, tiny budgets
        scene = write_scene(scene, work, "quick", caustics={"grid_resolution": 64},
                            render={"spp": 1}, size=(48, 27), mesh=meshes[0])
        args.ref_seconds, budgets, seeds, spp, samples = 2, [0.5], [1], 1, 500
        gammas, sweeps = [100], {"alpha": [2.0]}
        meshes = meshes[:1]

    print(f"reference: enumerate, {args.ref_seconds:g} s", flush=True)
    ref = work / "reference.exr"
    tools.render(scene, ref, "enumerate", 1000, budget=args.ref_seconds)
    if "convergence" in only:
        print("convergence:", flush=True)
        modes = tuple(args.modes.split(","))
        for m in modes:
            if m not in MODES:
                sys.exit(f"accuracy_time.py: --modes: unknown mode '{m}'")
        lt_ref = None
        if args.lighttrace_ref_seconds > 0:
            print(f"caustic reference: lighttrace, {args.lighttrace_ref_seconds:g} s", flush=True)
            lt_ref = work / "reference_lighttrace.exr"
            tools.render(scene, lt_ref, "lighttrace", 2000, budget=args.lighttrace_ref_seconds)
        write_csv(out / "convergence.csv",
                  convergence(tools, scene, ref, work, budgets, seeds, modes, lt_ref))
    if "gamma" in only:
        print("gamma sweep:", flush=True)
        write_csv(out / "gamma.csv",
                  gamma_sweep(tools, scene, ref, work, gammas, budgets[min(2, len(budgets) - 1)], seeds))
    if "bounds" in only:
        print("bounding-parameter sweeps:", flush=True)
        write_csv(out / "bounds.csv",
                  bounds_sweep(tools, scene, ref, work, sweeps, spp, seeds[:2], samples))
    if "scaling" in only:
        print("scaling with triangle count:", flush=True)
        finer = work / "plane28k.obj"
        if not args.quick and not finer.exists():
            subdivide_obj(meshes[-1], finer)
        write_csv(out / "scaling.csv",
                  scaling(tools, scene, work, meshes + ([] if args.quick else [finer]), spp, samples))
    from accuracy_plots import plot_all  # matplotlib only when the data exist
    plot_all(out)
    missing = [f"{stage}.png" for stage in ("convergence", "gamma", "bounds", "scaling")
               if stage in only and not (out / f"{stage}.png").exists()]
    if missing:
        sys.exit(f"accuracy_time.py: plots missing: {', '.join(missing)}")
    print(f"wrote CSV and PNG files to {out}")


if __name__ == "__main__":
    main()
