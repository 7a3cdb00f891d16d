#!/usr/bin/python3
"""Figures of a `tandemtune run --laws ...` study folder, with matplotlib from Debian.

Usage: study_plot.py DIR
Reads DIR/plot.json (the cases) and each case's analyze.csv, sweep.csv, table.csv and waveform.csv,
and writes DIR/figures/<name>.png and .svg: stability_map (the right-most eigenvalue at hover per
case), err_vs_pz (peak |Err_z| against P_Z at the report mass, one curve per case), optimum_vs_mass
(the refined optimum per mass against P*) and waveforms (Err_z and the beam's tilt against time at
the report mass and each case's optimum). Prints one line per figure. A missing or malformed input:
one line "error: ..." on stderr and exit 2.
"""
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stability_map  # noqa: E402
from plot import check_outputs, fail, plt, save  # noqa: E402

FIGURES = ["stability_map", "err_vs_pz", "optimum_vs_mass", "waveforms"]


def rows(path):
    if not os.path.isfile(path):
        fail(f"{path}: missing")
    if os.path.getsize(path) > stability_map.MAX_BYTES:
        fail(f"{path}: too large")
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def title(case):
    return f"{case['law']}, {case['grip']}" if case["grip"] != "paper" else "force, paper coupling"


def plot_cases(ax, cases, points, **style):
    """One line per case through points(case), a list of (x, y); a case without points is left out."""
    for c in cases:
        pts = points(c)
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], label=title(c), **style)


def main():
    if len(sys.argv) != 2:
        fail("usage: study_plot.py DIR")
    d = sys.argv[1]
    try:
        with open(os.path.join(d, "plot.json")) as f:
            meta = json.load(f)
        cases, mass = meta["cases"], float(meta["report_mass"])
    except (OSError, ValueError, KeyError) as e:
        fail(f"{os.path.join(d, 'plot.json')}: {e}")
    folder = lambda c, name: os.path.join(d, c["name"], name)  # noqa: E731

    check_outputs(d, FIGURES)
    os.makedirs(os.path.join(d, "figures"), exist_ok=True)
    stability_map.draw(os.path.join(d, "figures", "stability_map.png"),
                       [folder(c, "analyze.csv") for c in cases], [title(c) for c in cases])
    print("figures/stability_map.png")

    def err_vs_pz(c):
        pts = [(number(r["pz_rpm_per_N"]), number(r["peak_abs_m"]))
               for r in rows(folder(c, "sweep.csv")) if number(r["mass_kg"]) == mass]
        return [(g, 1e3 * e) for g, e in pts if math.isfinite(e)]

    def optimum(c):
        pts = [(number(r["mass_kg"]), number(r["pz_opt_rpm_per_N"]), r["status"])
               for r in rows(folder(c, "table.csv"))]
        return [(m, g) for m, g, s in pts if s in ("ok", "at_bound") and math.isfinite(g)]

    fig, ax = plt.subplots(figsize=(8, 5))
    plot_cases(ax, cases, err_vs_pz, marker=".")
    ax.set_yscale("log")
    ax.set_xlabel("follower gain P_Z [rpm/N]")
    ax.set_ylabel("peak |Err_z| [mm]")
    ax.set_title(f"peak |Err_z| against P_Z at mP = {mass:g} kg (diverged runs left out)")
    ax.legend(fontsize=8)
    save(fig, d, "err_vs_pz")

    fig, ax = plt.subplots(figsize=(8, 5))
    star = meta.get("pstar", [])
    ax.plot([p[0] for p in star], [p[1] for p in star], "k--", label="P* = 1/(4 sqrt(kF g m))")
    plot_cases(ax, cases, optimum, marker="o", ms=3)
    ax.set_xlabel("payload mass mP [kg]")
    ax.set_ylabel("optimal P_Z [rpm/N]")
    ax.set_title("refined optimum per mass against P* (at_bound rows are bounds)")
    ax.legend(fontsize=8)
    save(fig, d, "optimum_vs_mass")

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for k, c in enumerate(cases):  # one colour per case in both panels
        w = rows(folder(c, "waveform.csv"))
        t = [number(r["t_s"]) for r in w]
        top.plot(t, [1e3 * number(r["err_z_m"]) for r in w], color=f"C{k}", label=title(c))
        if "beam_tilt_rad" in (w[0] if w else {}):
            bottom.plot(t, [math.degrees(number(r["beam_tilt_rad"])) for r in w], color=f"C{k}")
    # A case that loses the beam errs by metres where the others err by millimetres: a symmetric
    # log axis, linear within 20 mm (2° of tilt), keeps both readable. A run that ends early
    # (tilted, diverged) ends its line there.
    top.set_yscale("symlog", linthresh=20.0)
    bottom.set_yscale("symlog", linthresh=2.0)
    top.set_ylabel("Err_z = z_L - z_F [mm], symlog")
    bottom.set_ylabel("beam tilt [deg], symlog")
    bottom.set_xlabel("t [s]")
    top.set_title(f"at mP = {mass:g} kg, each at its optimum P_Z")
    top.legend(fontsize=7)
    save(fig, d, "waveforms")


if __name__ == "__main__":
    main()
