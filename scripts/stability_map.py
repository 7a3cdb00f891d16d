#!/usr/bin/python3
"""Stability map of `tandemtune analyze` CSV files, with matplotlib from Debian.

Usage: stability_map.py OUT.png A.csv [B.csv ...]
One panel per CSV: the right-most eigenvalue's real part (of the closed loop linearised at hover)
over its first two columns (the scheduling variable and the gain), with the boundary Re = 0 drawn,
the unstable points marked and the untrusted ones (a degenerate linearisation) apart. Writes OUT.png and OUT.svg, each through a temporary file beside it
(mkstemp) renamed over it, with plot.py's writer. A missing or malformed input: one line "error: ..." on stderr, exit 2.
"""
import csv
import math
import os
import stat
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# plot.py's fixed figure metadata, its refusal and its atomic writer (mkstemp beside the target).
from plot import fail, plt, write_atomically  # noqa: E402
from matplotlib.colors import TwoSlopeNorm  # noqa: E402

MAX_BYTES = 64 << 20


def refuse_special(path):
    """A figure path that exists and is not a regular file is never replaced."""
    if os.path.lexists(path) and not stat.S_ISREG(os.stat(path).st_mode):
        fail(f"{path}: exists and is not a regular file")


def read(path):
    if not os.path.isfile(path):
        fail(f"{path}: not a readable file")
    if os.path.getsize(path) > MAX_BYTES:
        fail(f"{path}: larger than {MAX_BYTES >> 20} MiB")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2 or "rightmost_real_per_s" not in rows[0] or "stable" not in rows[0]:
        fail(f"{path}: not a CSV of tandemtune analyze")
    head = rows[0]
    col, verdict = head.index("rightmost_real_per_s"), head.index("stable")
    points = []
    try:
        for r in rows[1:]:
            if r[verdict] not in ("yes", "no", "untrusted"):
                raise ValueError(r[verdict])
            value = float(r[col]) if r[verdict] != "untrusted" else math.nan
            points.append((float(r[0]), float(r[1]), value, r[verdict]))
    except (ValueError, IndexError):
        fail(f"{path}: a row is not numeric")
    return head[0], head[1], points


def label(column):
    """'mass_kg' -> 'mass [kg]', 'pz_rpm_per_N' -> 'P_Z [rpm/N]'."""
    if column == "mass_kg":
        return "payload mass mP [kg]"
    if column == "pz_rpm_per_N":
        return "follower gain P_Z [rpm/N]"
    return column


def draw(out, files, titles=None):
    """The map of `files` into out (.png) and its .svg; titles default to the files' names."""
    data = [read(p) for p in files]
    columns = min(len(files), 3)
    rows = math.ceil(len(files) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.4 * rows), squeeze=False,
                             layout="constrained")
    values = [p[2] for _, _, pts in data for p in pts if math.isfinite(p[2])]
    span = max([abs(v) for v in values] + [1e-9])
    # Real parts span decades: the colour is a signed log scale, diverging at 0.
    norm = TwoSlopeNorm(vmin=-math.log10(1 + span), vcenter=0.0, vmax=math.log10(1 + span))
    for k, (path, (xcol, ycol, pts)) in enumerate(zip(files, data)):
        ax = axes[k // columns][k % columns]
        xs = sorted({p[0] for p in pts})
        ys = sorted({p[1] for p in pts})
        grid = [[math.nan] * len(xs) for _ in ys]
        for x, y, v, _ in pts:
            if math.isfinite(v):
                grid[ys.index(y)][xs.index(x)] = math.copysign(math.log10(1 + abs(v)), v)
        ax.grid(False)
        mesh = ax.pcolormesh(xs, ys, grid, cmap="RdBu_r", norm=norm, shading="nearest")
        signs = {v > 0 for row in grid for v in row if math.isfinite(v)}
        if len(xs) > 1 and len(ys) > 1 and len(signs) == 2:
            ax.contour(xs, ys, grid, levels=[0.0], colors="k", linewidths=1.2)
        bad = [(x, y) for x, y, _, stable in pts if stable == "no"]
        if bad:
            ax.plot([b[0] for b in bad], [b[1] for b in bad], "kx", ms=3, label="unstable")
        odd = [(x, y) for x, y, _, stable in pts if stable == "untrusted"]
        if odd:
            ax.plot([b[0] for b in odd], [b[1] for b in odd], "o", color="0.5", ms=3,
                    label="untrusted")
        if bad or odd:
            ax.legend(loc="upper right", fontsize=7)
        title = titles[k] if titles else os.path.splitext(os.path.basename(path))[0]
        ax.set_title(title, fontsize=9)
        ax.set_xlabel(label(xcol))
        ax.set_ylabel(label(ycol))
    for k in range(len(files), rows * columns):
        axes[k // columns][k % columns].axis("off")
    bar = fig.colorbar(mesh, ax=axes, shrink=0.6)
    bar.set_label("right-most Re(λ): sign · log10(1 + |Re λ| [1/s])")
    fig.suptitle("Closed loop linearised at hover: right-most eigenvalue (black line: Re λ = 0)")
    for path in (out, out[:-4] + ".svg"):
        refuse_special(path)
    write_atomically(fig, out, "png", {"Software": None})
    write_atomically(fig, out[:-4] + ".svg", "svg", {"Date": None, "Creator": None})
    plt.close(fig)


def main():
    if len(sys.argv) < 3 or not sys.argv[1].endswith(".png"):
        fail("usage: stability_map.py OUT.png A.csv [B.csv ...]")
    draw(sys.argv[1], sys.argv[2:])
    print(sys.argv[1])


if __name__ == "__main__":
    main()
