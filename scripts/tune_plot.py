#!/usr/bin/python3
"""The figure of a `tandemtune tune-schedule` folder, with matplotlib from Debian.

Usage: tune_plot.py DIR
Reads DIR/validation.csv (each form's and stage's objective at the held-out masses, and the
per-mass optimum there) and DIR/recommended.json's sibling plot.json (the recommended row and the
acceptance limit), and writes DIR/figures/comparison.png and .svg: the objective against the mass
per form and stage with the optimum in black (acceptance.max_error dashed where it is near the
curves), and below it the ratio to the optimum; the recommended schedule bold. Prints one line per figure. A missing or malformed input: one line "error: ..." on stderr
and exit 2.
"""
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stability_map  # noqa: E402
from plot import check_outputs, fail, plt, save  # noqa: E402

FIGURES = ["comparison"]


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def main():
    if len(sys.argv) != 2:
        fail("usage: tune_plot.py DIR")
    d = sys.argv[1]
    check_outputs(d, FIGURES)
    path = os.path.join(d, "validation.csv")
    if not os.path.isfile(path):
        fail(f"{path}: missing")
    if os.path.getsize(path) > stability_map.MAX_BYTES:
        fail(f"{path}: too large")
    try:
        with open(os.path.join(d, "plot.json")) as f:
            meta = json.load(f)
        chosen = (meta["recommended_form"], meta["recommended_stage"])
        limit, unit = float(meta["max_error"]), meta["unit"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        fail(f"{os.path.join(d, 'plot.json')}: {e}")
    with open(path, newline="") as f:
        table = list(csv.DictReader(f))
    curves, optimum = {}, {}
    for r in table:
        try:
            key, m = (r["form"], r["stage"]), float(r["mass_kg"])
        except (KeyError, ValueError):
            fail(f"{path}: expected form,stage,mass_kg,objective_m,optimum_m")
        curves.setdefault(key, []).append((m, 1e3 * number(r["objective_m"])))
        optimum[m] = 1e3 * number(r["optimum_m"])
    fig, (ax, ratio) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for k, (key, pts) in enumerate(curves.items()):
        bold = key == tuple(chosen)
        style = dict(marker="o", markersize=3, linewidth=2.5 if bold else 1.0, color=f"C{k % 10}")
        label = f"{key[0]}, {key[1]}" + (" (recommended)" if bold else "")
        ax.plot([p[0] for p in pts], [p[1] for p in pts], label=label, **style)
        ratio.plot([p[0] for p in pts], [p[1] / optimum[p[0]] for p in pts], **style)
    masses = sorted(optimum)
    ax.plot(masses, [optimum[m] for m in masses], color="black", linewidth=1.5,
            label="per-mass optimum")
    top = max([v for pts in curves.values() for _, v in pts if math.isfinite(v)] + [0.0])
    if 1e3 * limit <= 1.5 * top:  # the limit where it is near the curves, else said in the title
        ax.axhline(1e3 * limit, color="grey", linestyle="--", label="acceptance.max_error")
        top = max(top, 1e3 * limit)
    ax.set_ylim(0.0, 1.1 * top if top > 0 else 1.0)
    ax.set_ylabel(f"objective [m{unit}]")
    ax.set_title(f"schedule forms at the held-out masses (acceptance.max_error {1e3 * limit:g} "
                 f"m{unit})")
    ax.legend(fontsize=7)
    ratio.axhline(1.0, color="black", linewidth=1.0)
    ratio.set_ylabel("objective / per-mass optimum")
    ratio.set_xlabel("mP [kg]")
    save(fig, d, "comparison")


if __name__ == "__main__":
    main()
