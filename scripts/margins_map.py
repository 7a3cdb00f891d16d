#!/usr/bin/python3
"""Stability margins of a `tandemtune analyze --margins LOOP` CSV file, with matplotlib from Debian.

Usage: margins_map.py OUT.png A.csv
Four heat maps over the CSV's grid (its columns before `stable`: the first on the x axis, the
second, if any, on the y axis): the phase margin pm_deg, the upward gain margin gm_up_db, the disk
margin disk_alpha and the delay margin delay_margin_s of the loop. An infinite margin (no crossing)
is drawn in a colour of its own beyond the scale (the colour bar's end says which), a point without
a value is left blank, and the points whose closed loop is not stable (stable = no, or untrusted: a
degenerate linearisation) are marked with an x. With more than two grid columns each cell shows the
worst (smallest) margin over the further columns. Writes OUT.png and OUT.svg, each through a
temporary file beside it (mkstemp) renamed over it, with plot.py's writer, and prints OUT.png. A
missing or malformed input, or an output path that exists and is not a regular file: one line
"error: ..." on stderr, exit 2.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# plot.py's figure checks, its safe text and its atomic writer (mkstemp beside the target).
from plot import cell_number, drawable, fail, figure_main, plt, read_rows, save_figure  # noqa: E402
import matplotlib.patheffects as patheffects  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402
import numpy as np  # noqa: E402

# The panels: column, title, colour bar label.
PANELS = (("pm_deg", "phase margin PM", "PM [deg]"),
          ("gm_up_db", "upward gain margin GM_up", "GM_up [dB]"),
          ("disk_alpha", "disk margin α", "α [-]"),
          ("delay_margin_s", "delay margin", "delay margin [s]"))
VERDICTS = ("yes", "no", "untrusted")
# +inf and -inf: beyond either end of the colour scale, each a colour of its own (and its name).
OVER, UNDER = ("tab:pink", "pink"), ("black", "black")
ANNOTATE = (10, 12)  # the values are written into the cells of grids up to this many columns, rows


def label(column):
    """'mass_kg' -> 'payload mass mP [kg]', 'pz_rpm_per_N' -> 'follower gain P_Z [rpm/N]'."""
    if column == "mass_kg":
        return "payload mass mP [kg]"
    if column == "pz_rpm_per_N":
        return "follower gain P_Z [rpm/N]"
    return drawable(column)


def read(path):
    """The grid's columns, the loops' names and the points: (x, y, {margin: value}, verdict)."""
    rows = read_rows(path, ("stable", "loop") + tuple(p[0] for p in PANELS),
                     "tandemtune analyze --margins")
    head = rows[0]
    grid = head[:head.index("stable")]
    if not grid:
        fail(f"{path}: line 1: no grid column before 'stable'")
    at = {c: head.index(c) for c in ["stable", "loop"] + [p[0] for p in PANELS]}
    loops, points = [], []
    for line, cells in enumerate(rows[1:], start=2):
        if not cells:
            continue
        if len(cells) != len(head):
            fail(f"{path}: line {line}: has {len(cells)} cells, the header {len(head)}")
        x = cell_number(path, line, grid[0], cells[0], finite=True)
        y = cell_number(path, line, grid[1], cells[1], finite=True) if len(grid) > 1 else 0.0
        for k in range(2, len(grid)):
            cell_number(path, line, grid[k], cells[k], finite=True)
        verdict = cells[at["stable"]].strip()
        if verdict not in VERDICTS:
            fail(f"{path}: line {line}: stable: expected yes, no or untrusted, got "
                 f"'{drawable(verdict)}'")
        loop = cells[at["loop"]].strip()
        if loop not in loops:
            loops.append(loop)
        values = {c: cell_number(path, line, c, cells[at[c]], empty_nan=True)
                  for c, _, _ in PANELS}
        points.append((x, y, values, verdict))
    if not points:
        fail(f"{path}: no data rows")
    return grid, loops, points


def edges(values):
    """Cell edges around sorted grid values, halfway between neighbours; a lone value gets a cell
    of its own width so that a single row or column still shows."""
    if len(values) == 1:
        half = 0.1 * abs(values[0]) if values[0] != 0 else 0.5
        return [values[0] - half, values[0] + half]
    mids = [(a + b) / 2 for a, b in zip(values, values[1:])]
    return [2 * values[0] - mids[0]] + mids + [2 * values[-1] - mids[-1]]


def smaller(a, b):
    """The worse of two margins, a missing value (nan) counting as neither."""
    if math.isnan(a):
        return b
    return a if math.isnan(b) else min(a, b)


def cells(points, xs, ys):
    """Per grid cell the worst margin of each kind and the worst verdict."""
    grid = {c: np.full((len(ys), len(xs)), np.nan) for c, _, _ in PANELS}
    verdicts = {}
    ix, iy = {x: i for i, x in enumerate(xs)}, {y: i for i, y in enumerate(ys)}
    for x, y, values, verdict in points:
        i, j = iy[y], ix[x]
        for c, v in values.items():
            grid[c][i, j] = smaller(grid[c][i, j], v)
        before = verdicts.get((x, y), "yes")
        verdicts[(x, y)] = "no" if "no" in (before, verdict) else (
            "untrusted" if "untrusted" in (before, verdict) else "yes")
    return grid, verdicts


def panel(fig, ax, xs, ys, z, title, unit, marked):
    """One heat map; +inf and -inf beyond the ends of the colour scale. The values written into the
    cells sit below the x of a marked cell."""
    finite = z[np.isfinite(z)]
    low, high = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if low == high:
        half = 0.05 * abs(low) if low != 0 else 0.5
        low, high = low - half, high + half
    over, under = bool(np.any(z == math.inf)), bool(np.any(z == -math.inf))
    span = high - low
    shown = np.where(z == math.inf, high + span, np.where(z == -math.inf, low - span, z))
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_over(OVER[0])
    cmap.set_under(UNDER[0])
    cmap.set_bad((0, 0, 0, 0))
    norm = Normalize(vmin=low, vmax=high)
    ax.grid(False)
    mesh = ax.pcolormesh(edges(xs), edges(ys), np.ma.masked_invalid(shown), cmap=cmap, norm=norm,
                         shading="flat")
    extend = {(False, False): "neither", (True, False): "max", (False, True): "min",
              (True, True): "both"}[(over, under)]
    notes = ([f"{OVER[1]}: +∞"] if over else []) + ([f"{UNDER[1]}: -∞"] if under else [])
    bar = fig.colorbar(mesh, ax=ax, extend=extend, extendfrac=0.08 if (over or under) else None)
    bar.set_label(unit + (f"  ({', '.join(notes)})" if notes else ""))
    if len(xs) <= ANNOTATE[0] and len(ys) <= ANNOTATE[1]:
        stroke = [patheffects.withStroke(linewidth=2.2, foreground="white")]
        for i, y in enumerate(ys):
            for j, x in enumerate(xs):
                v = z[i, j]
                if math.isnan(v):
                    continue
                word = "∞" if v == math.inf else "-∞" if v == -math.inf else f"{v:.3g}"
                below = (x, y) in marked
                ax.annotate(word, (x, y), xytext=(0, -9 if below else 0),
                            textcoords="offset points", ha="center",
                            va="top" if below else "center", fontsize=8, zorder=4,
                            path_effects=stroke)
    ax.set_title(title, fontsize=10)


def draw(out, path):
    """The margins of `path` into out (.png) and its .svg."""
    grid, loops, points = read(path)
    xs = sorted({p[0] for p in points})
    ys = sorted({p[1] for p in points})
    z, verdicts = cells(points, xs, ys)
    fig, axes = plt.subplots(2, 2, figsize=(10.0, 7.6), layout="constrained")
    unstable = [k for k, v in verdicts.items() if v == "no"]
    untrusted = [k for k, v in verdicts.items() if v == "untrusted"]
    for ax, (column, title, unit) in zip(axes.flat, PANELS):
        panel(fig, ax, xs, ys, z[column], title, unit, set(unstable) | set(untrusted))
        if unstable:
            ax.plot([k[0] for k in unstable], [k[1] for k in unstable], "x", color="red",
                    ms=11, mew=1.6, zorder=3)
        if untrusted:
            ax.plot([k[0] for k in untrusted], [k[1] for k in untrusted], "x", color="0.55",
                    ms=11, mew=1.6, zorder=3)
        ax.set_xlabel(label(grid[0]))
        if len(xs) <= 12:
            ax.set_xticks(xs, [f"{x:g}" for x in xs])
        if len(grid) > 1:
            ax.set_ylabel(label(grid[1]))
            if len(ys) <= 12:
                ax.set_yticks(ys, [f"{y:g}" for y in ys])
        else:
            ax.set_yticks([])
    name = ", ".join(drawable(loop) if loop else "?" for loop in loops[:4]) + \
        (", ..." if len(loops) > 4 else "")
    worst = f", worst over {', '.join(drawable(c) for c in grid[2:])}" if len(grid) > 2 else ""
    keys = (["red x: closed loop unstable"] if unstable else []) + \
        (["grey x: untrusted (degenerate linearisation)"] if untrusted else []) + \
        ["blank: no value"]
    fig.suptitle(f"Stability margins of loop {name}{worst}\n({'; '.join(keys)})")
    save_figure(fig, out)


if __name__ == "__main__":
    figure_main("margins_map.py", draw)
