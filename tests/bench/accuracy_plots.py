# SPDX-License-Identifier: Apache-2.0
"""PNG plots of the CSV files accuracy_time.py writes (matplotlib, Agg backend)."""
import csv
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLORS = {"bounded": "tab:blue", "enumerate": "tab:orange", "lighttrace": "tab:green",
          "auto": "tab:red"}


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def num(row, key):
    try:
        return float(row[key])
    except (KeyError, ValueError):
        return float("nan")


def mean_spread(rows, x_key, y_key):
    """Groups rows by x; returns x, mean y, min y, max y (the spread over seeds)."""
    groups = defaultdict(list)
    for row in rows:
        groups[num(row, x_key)].append(num(row, y_key))
    xs = sorted(groups)
    ys = [np.array(groups[x]) for x in xs]
    return (np.array(xs), np.array([y.mean() for y in ys]), np.array([y.min() for y in ys]),
            np.array([y.max() for y in ys]))


def by_budget(rows, y_key):
    """Groups rows by time budget; returns mean render time, mean y, min y, max y."""
    groups = defaultdict(list)
    for row in rows:
        groups[num(row, "budget_s")].append(row)
    xs, ys, los, his = [], [], [], []
    for budget in sorted(groups):
        y = np.array([num(r, y_key) for r in groups[budget]])
        xs.append(np.mean([num(r, "render_s") for r in groups[budget]]))
        ys.append(y.mean())
        los.append(y.min())
        his.append(y.max())
    return np.array(xs), np.array(ys), np.array(los), np.array(his)


def plot_convergence(out):
    rows = read(out / "convergence.csv")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key, title in ((axes[0], "relmse_caustic", "caustic AOV"),
                           (axes[1], "relmse", "full image")):
        for mode in COLORS:
            sel = [r for r in rows if r["mode"] == mode]
            if not sel:
                continue
            x, y, lo, hi = by_budget(sel, key)
            ax.errorbar(x, y, yerr=[y - lo, hi - y], marker="o", capsize=3,
                        color=COLORS[mode], label=mode)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render time [s] (precompute excluded; mean over seeds)")
        ax.set_ylabel("relMSE vs enumerate reference")
        ax.set_title(f"Equal-time error, {title}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / "convergence.png", dpi=110)
    plt.close(fig)


def plot_gamma(out):
    rows = read(out / "gamma.csv")
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    x, y, lo, hi = mean_spread(rows, "gamma", "relmse_caustic")
    ax.errorbar(x, y, yerr=[y - lo, hi - y], marker="o", capsize=3)
    ax.set_xscale("log")
    ax.set_yscale("log")
    budget = rows[0]["budget_s"] if rows else "?"
    ax.set_xlabel("gamma (selection probability per unit bound) [m^2/W]")
    ax.set_ylabel("relMSE (caustic AOV)")
    ax.set_title(f"gamma sweep at {budget} s render time")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "gamma.png", dpi=110)
    plt.close(fig)


def plot_bounds(out):
    rows = read(out / "bounds.csv")
    params = sorted({r["param"] for r in rows})
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for param in params:
        sel = sorted((r for r in rows if r["param"] == param), key=lambda r: num(r, "value"))
        t = [num(r, "precompute_s") for r in sel]
        axes[0].plot(t, [num(r, "bound_over_true_p99") for r in sel], marker="o", label=param)
        axes[1].plot(t, [num(r, "entries") for r in sel], marker="o", label=param)
        axes[2].plot(t, [num(r, "relmse_caustic") for r in sel], marker="o", label=param)
        for r, x in zip(sel, t):
            axes[0].annotate(r["value"], (x, num(r, "bound_over_true_p99")), fontsize=7)
    labels = ("p99 of bound / true irradiance", "table entries",
              "relMSE of a bounded render (caustic AOV)")
    for ax, label in zip(axes, labels):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("precompute time [s]")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_title("tightness bought by precompute")
    axes[1].set_title("table size")
    spp = rows[0]["spp"] if rows else "?"
    axes[2].set_title(f"render error at {spp} spp")
    fig.tight_layout()
    fig.savefig(out / "bounds.png", dpi=110)
    plt.close(fig)


def plot_scaling(out):
    rows = read(out / "scaling.csv")
    fig, ax = plt.subplots(figsize=(6, 4.2))
    tris = [num(r, "triangles") for r in rows]
    ax.plot(tris, [num(r, "precompute_s") for r in rows], marker="o", label="precompute [s]")
    ax.plot(tris, [num(r, "render_s") for r in rows], marker="s",
            label=f"render at {rows[0]['spp'] if rows else '?'} spp [s]")
    ax.plot(tris, [num(r, "entry_bytes") / 1e6 for r in rows], marker="^",
            label="table entries x 8 B [MB]")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("specular triangles")
    ax.set_title("scaling with triangle count")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "scaling.png", dpi=110)
    plt.close(fig)


def plot_all(out):
    out = Path(out)
    for name, plot in (("convergence", plot_convergence), ("gamma", plot_gamma),
                       ("bounds", plot_bounds), ("scaling", plot_scaling)):
        if (out / f"{name}.csv").exists():
            plot(out)


if __name__ == "__main__":
    import sys

    plot_all(sys.argv[1] if len(sys.argv) > 1 else ".")
