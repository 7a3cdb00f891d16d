#!/usr/bin/python3
"""Bode plot of a `tandemtune analyze --bode FROM:TO --bode-out A.csv` CSV file, with matplotlib
from Debian.

Usage: bode_plot.py OUT.png A.csv
One curve per grid point (the tuple of the CSV's columns before `from`), in the order of the rows:
the magnitude magnitude_db [dB] above and the phase phase_deg [deg] below, against the frequency
w_rad_s [rad/s] on a shared log axis. A value nan (or a frequency that is not positive) leaves a gap
in its curve. The response of the open loop (from = open) has its 0 dB and -180 deg lines drawn.
With more than 8 curves the colours run along a colour map and the legend names 8 of them. Writes
OUT.png and OUT.svg, each through a temporary file beside it (mkstemp) renamed over it, with
plot.py's writer, and prints OUT.png. A missing or malformed input, or an output path that exists
and is not a regular file: one line "error: ..." on stderr, exit 2.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# plot.py's figure checks, its safe text and its atomic writer (mkstemp beside the target).
from plot import cell_number, drawable, fail, figure_main, plt, read_rows, save_figure  # noqa: E402
from matplotlib.ticker import MultipleLocator  # noqa: E402

COLUMNS = ("from", "to", "unit", "w_rad_s", "magnitude_db", "phase_deg")
LEGEND = 8  # at most this many curves by name; beyond, a colour map and a sample of the names


def point(column, value):
    """One grid value for a legend: 'mP 2.5 kg', 'P_Z 140 rpm/N', otherwise 'column=value'."""
    if column == "mass_kg":
        return f"mP {value:g} kg"
    if column == "pz_rpm_per_N":
        return f"P_Z {value:g} rpm/N"
    return f"{drawable(column)}={value:g}"


def read(path):
    """The grid's columns and the curves: {(grid values, from, to): [(w, dB, deg)]} in row order,
    each with its unit."""
    rows = read_rows(path, COLUMNS, "tandemtune analyze --bode-out")
    head = rows[0]
    grid = head[:head.index("from")]
    at = {c: head.index(c) for c in COLUMNS}
    curves, units = {}, {}
    for line, cells in enumerate(rows[1:], start=2):
        if not cells:
            continue
        if len(cells) != len(head):
            fail(f"{path}: line {line}: has {len(cells)} cells, the header {len(head)}")
        values = tuple(cell_number(path, line, c, cells[k], finite=True)
                       for k, c in enumerate(grid))
        source, target = cells[at["from"]].strip(), cells[at["to"]].strip()
        if not source or not target:
            fail(f"{path}: line {line}: from and to must not be empty")
        w, db, deg = (cell_number(path, line, c, cells[at[c]])
                      for c in ("w_rad_s", "magnitude_db", "phase_deg"))
        # A gap where a value is missing or infinite (a pole on the axis); log axes need w > 0.
        w = w if math.isfinite(w) and w > 0 else math.nan
        db, deg = (v if math.isfinite(v) else math.nan for v in (db, deg))
        key = (values, source, target)
        curve = curves.setdefault(key, [])
        last = next((p[0] for p in reversed(curve) if math.isfinite(p[0])), math.nan)
        if w < last:  # the frequency starts over (a repeated sweep): no line drawn back
            curve.append((math.nan, math.nan, math.nan))
        curve.append((w, db, deg))
        units.setdefault(key, cells[at["unit"]].strip())
    if not curves:
        fail(f"{path}: no data rows")
    if not any(math.isfinite(p[0]) for curve in curves.values() for p in curve):
        fail(f"{path}: no positive finite frequency w_rad_s to draw")
    return grid, curves, units


def transfer(source, target):
    return f"open loop L of {drawable(target)}" if source == "open" else \
        f"{drawable(source)} -> {drawable(target)}"


def draw(out, path):
    """The Bode plot of `path` into out (.png) and its .svg."""
    grid, curves, units = read(path)
    pairs = list(dict.fromkeys((k[1], k[2]) for k in curves))
    fig, axes = plt.subplots(2, 1, figsize=(9.0, 6.4), sharex=True, layout="constrained")
    many = len(curves) > LEGEND
    cmap = plt.get_cmap("viridis")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    named = {round(i * (len(curves) - 1) / (LEGEND - 1)) for i in range(LEGEND)} if many else None
    lines = []
    for i, ((values, source, target), curve) in enumerate(curves.items()):
        name = ", ".join(point(c, v) for c, v in zip(grid, values))
        if len(pairs) > 1 or not name:
            name = f"{transfer(source, target)}{': ' if name else ''}{name}"
        colour = cmap(0.9 * i / (len(curves) - 1)) if many else colours[i % len(colours)]
        w = [p[0] for p in curve]
        top, = axes[0].plot(w, [p[1] for p in curve], color=colour, lw=1.3)
        axes[1].plot(w, [p[2] for p in curve], color=colour, lw=1.3)
        if named is None or i in named:
            lines.append((top, name))
    if many:
        lines.append((plt.Line2D([], [], linestyle="none"), f"… ({len(curves)} curves in all)"))
    axes[1].set_xscale("log")
    if any(source == "open" for source, _ in pairs):
        axes[0].axhline(0.0, color="0.3", lw=0.9, ls="--")
        axes[1].axhline(-180.0, color="0.3", lw=0.9, ls="--")
    symbol = "|L|" if all(source == "open" for source, _ in pairs) else "|H|"
    unit = ", ".join(drawable(u) if u else "-" for u in dict.fromkeys(units.values()))
    axes[0].set_ylabel(f"{symbol} [dB, {unit}]")
    axes[1].set_ylabel("phase [deg]")
    axes[1].set_xlabel("frequency ω [rad/s]")
    phases = [p[2] for curve in curves.values() for p in curve if math.isfinite(p[2])]
    if phases:
        span = max(phases) - min(phases)
        axes[1].yaxis.set_major_locator(MultipleLocator(
            45 if span <= 360 else 90 if span <= 720 else 180 if span <= 1440 else 360))
    axes[0].legend([h for h, _ in lines], [n for _, n in lines], loc="upper left",
                   bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0.0)
    title = "; ".join(transfer(s, t) for s, t in pairs[:3]) + ("; ..." if len(pairs) > 3 else "")
    axes[0].set_title(title)
    save_figure(fig, out)


if __name__ == "__main__":
    figure_main("bode_plot.py", draw)
