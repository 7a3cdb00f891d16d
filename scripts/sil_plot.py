#!/usr/bin/python3
"""The figures of a `tandemtune sil` folder, with matplotlib from Debian.

Usage: sil_plot.py DIR
Reads DIR/sil_series.csv (Err_z against time per mass, the continuous law and the generated code)
and writes DIR/figures/sil.png and .svg, one panel per mass with the two series overlaid and their
difference below; reads DIR/rates.csv (the rate study) and writes DIR/figures/rate_cost.png and
.svg, |err_sil - err_continuous| against the rate on log axes per mass and precision, with a line
of slope -1 (first order) for reference. Either input may be absent. Prints one line per figure.
A missing or malformed input: one line "error: ..." on stderr and exit 2.
"""
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot import check_outputs, fail, plt, save  # noqa: E402

FIGURES = ["sil", "rate_cost"]
MAX_BYTES = 512 << 20


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def rows(path, columns):
    if os.path.getsize(path) > MAX_BYTES:
        fail(f"{path}: too large")
    with open(path, newline="") as f:
        table = list(csv.DictReader(f))
    for c in columns:
        if table and c not in table[0]:
            fail(f"{path}: expected a column {c}")
    return table


def series_figure(d, path):
    table = rows(path, ["t_s", "mass_kg", "err_z_continuous_m", "err_z_sil_m"])
    by_mass = {}
    for r in table:
        by_mass.setdefault(number(r["mass_kg"]), []).append(
            (number(r["t_s"]), 1e3 * number(r["err_z_continuous_m"]),
             1e3 * number(r["err_z_sil_m"])))
    if not by_mass:
        fail(f"{path}: no rows")
    masses = sorted(by_mass)
    fig, axes = plt.subplots(2, len(masses), figsize=(3.6 * len(masses), 5.6), sharex=True,
                             squeeze=False, gridspec_kw={"height_ratios": [3, 1]})
    for j, m in enumerate(masses):
        t, c, s = zip(*by_mass[m])
        top, bottom = axes[0][j], axes[1][j]
        top.plot(t, c, color="black", lw=1.4, label="continuous law")
        top.plot(t, s, color="tab:red", lw=1.0, ls="--", label="generated code")
        top.set_title(f"mP = {m:g} kg")
        bottom.plot(t, [b - a for a, b in zip(c, s)], color="tab:red", lw=1.0)
        bottom.set_xlabel("t [s]")
        if j == 0:
            top.set_ylabel("Err_z [mm]")
            bottom.set_ylabel("code - continuous [mm]")
            top.legend(loc="best")
    fig.tight_layout()
    save(fig, d, "sil")


def rate_figure(d, path):
    table = rows(path, ["rate_hz", "precision", "mass_kg", "difference_m"])
    curves = {}
    for r in table:
        key = (number(r["mass_kg"]), r["precision"])
        curves.setdefault(key, []).append((number(r["rate_hz"]),
                                           1e3 * abs(number(r["difference_m"]))))
    if not curves:
        fail(f"{path}: no rows")
    fig, ax = plt.subplots(figsize=(7, 5))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    masses = sorted({m for m, _ in curves})
    top = 0.0
    for (m, precision), pts in sorted(curves.items()):
        pts = sorted(p for p in pts if p[1] > 0 and math.isfinite(p[1]))
        if not pts:
            continue
        rates, diffs = zip(*pts)
        top = max(top, diffs[0])
        ax.plot(rates, diffs, marker="o" if precision == "double" else "x",
                ls="-" if precision == "double" else ":",
                color=colors[masses.index(m) % len(colors)], label=f"{m:g} kg, {precision}")
    all_rates = sorted({number(r["rate_hz"]) for r in table})
    if top > 0 and len(all_rates) > 1:
        f0 = all_rates[0]
        ax.plot(all_rates, [top * f0 / f for f in all_rates], color="gray", lw=0.8, ls="--",
                label="slope -1 (first order)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("controller rate [Hz]")
    ax.set_ylabel("|peak |Err_z| of the code - of the continuous law| [mm]")
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    save(fig, d, "rate_cost")


def main():
    if len(sys.argv) != 2:
        fail("usage: sil_plot.py DIR")
    d = sys.argv[1]
    check_outputs(d, FIGURES)
    series = os.path.join(d, "sil_series.csv")
    rates = os.path.join(d, "rates.csv")
    if not os.path.isfile(series) and not os.path.isfile(rates):
        fail(f"{d}: has neither sil_series.csv nor rates.csv")
    if os.path.isfile(series):
        series_figure(d, series)
    if os.path.isfile(rates):
        rate_figure(d, rates)


if __name__ == "__main__":
    main()
