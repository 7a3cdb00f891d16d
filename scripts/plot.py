#!/usr/bin/python3
"""Figures of a `tandemtune run` folder (issue 5), with matplotlib from Debian (python3-matplotlib).

Usage: plot.py DIR
Reads the run's CSV files in DIR (fixed names, written by `tandemtune run`) and writes
DIR/figures/<name>.png and .svg. Prints one line per figure. Exit code 2 on a missing input.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Fixed metadata so that the same data give the same files (SPEC §7: figures are best effort).
plt.rcParams.update({
    "svg.hashsalt": "tandemtune",
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
})
SIZE = (8.0, 5.0)  # inches; 800 x 500 pixels at 100 dpi


def read(directory, name):
    path = os.path.join(directory, name)
    if not os.path.exists(path):
        sys.stderr.write(f"plot.py: error: {path}: missing\n")
        sys.exit(2)
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(text):
    return float(text) if text not in ("", None) else math.nan


def save(fig, directory, name):
    out = os.path.join(directory, "figures")
    os.makedirs(out, exist_ok=True)
    fig.savefig(os.path.join(out, name + ".png"), metadata={"Software": None})
    fig.savefig(os.path.join(out, name + ".svg"), metadata={"Date": None, "Creator": None})
    plt.close(fig)
    print(f"figures/{name}.png")


def err_vs_pz(d, sweep, table):
    """Fig. 8: peak |Err_z| against P_Z for several masses, minima marked."""
    fig, ax = plt.subplots(figsize=SIZE)
    masses = sorted({num(r["mass_kg"]) for r in sweep})
    shown = [m for i, m in enumerate(masses) if i % max(1, len(masses) // 6) == 0 or m == masses[-1]]
    opt = {num(r["mass_kg"]): r for r in table}
    cmap = plt.get_cmap("viridis")
    for i, m in enumerate(shown):
        rows = [r for r in sweep if num(r["mass_kg"]) == m]
        color = cmap(i / max(1, len(shown) - 1))
        ax.plot([num(r["pz_rpm_per_N"]) for r in rows], [100 * num(r["err_m"]) for r in rows],
                color=color, marker=".", label=f"mP = {m:g} kg")
        if m in opt and opt[m]["pz_opt_rpm_per_N"]:
            ax.plot(num(opt[m]["pz_opt_rpm_per_N"]), 100 * num(opt[m]["err_opt_m"]), "o",
                    color=color, markeredgecolor="black", markersize=8)
    ax.set_xlabel("follower vertical gain P_Z [rpm/N]")
    ax.set_ylabel("peak |Err_z| [cm]")
    ax.set_title("Peak height error against P_Z (circles: refined optimum)")
    ax.legend()
    save(fig, d, "err_vs_pz")


def pz_opt_vs_mass(d, table, curve, article):
    """Figs. 9 and 11: P_Z,opt against mass: grid, refined, fitted TS curve, the article's Table 2."""
    fig, ax = plt.subplots(figsize=SIZE)
    ok = [r for r in table if r["pz_opt_rpm_per_N"]]
    ax.plot([num(r["mass_kg"]) for r in ok], [num(r["pz_grid_rpm_per_N"]) for r in ok], "s",
            color="0.6", label="grid optimum")
    ax.plot([num(r["mass_kg"]) for r in ok], [num(r["pz_opt_rpm_per_N"]) for r in ok], "o",
            color="tab:blue", label="refined optimum (NLopt)")
    ax.plot([num(r["mass_kg"]) for r in curve], [num(r["pz_schedule_rpm_per_N"]) for r in curve],
            "-", color="tab:red", label="fitted Takagi-Sugeno schedule")
    ax.plot([num(r["mass_kg"]) for r in article], [num(r["pz_opt_rpm_per_N"]) for r in article],
            "x", color="black", label="article, Table 2")
    ax.set_xlabel("payload mass mP [kg]")
    ax.set_ylabel("optimal gain P_Z,opt [rpm/N]")
    ax.set_title("Optimal follower gain against payload mass")
    ax.legend()
    save(fig, d, "pz_opt_vs_mass")


def membership(d, mf):
    """Fig. 10: the membership functions of the fitted schedule."""
    fig, ax = plt.subplots(figsize=SIZE)
    names = [k for k in mf[0].keys() if k != "mass_kg"]
    x = [num(r["mass_kg"]) for r in mf]
    for n in names:
        ax.plot(x, [num(r[n]) for r in mf], label=n)
    ax.set_xlabel("payload mass mP [kg]")
    ax.set_ylabel("degree of membership [-]")
    ax.set_ylim(-0.02, 1.05)
    ax.set_title("Membership functions of the schedule's rules")
    ax.legend(ncol=min(6, len(names)))
    save(fig, d, "membership")


def trajectories(d, run, title):
    """Figs. 13 and 14: leader and follower positions and Err_z for one run."""
    fig, axes = plt.subplots(2, 1, figsize=SIZE, sharex=True)
    t = [num(r["t_s"]) for r in run]
    for axis, style in (("x", "-"), ("y", "--"), ("z", ":")):
        axes[0].plot(t, [num(r[f"leader_{axis}_m"]) for r in run], style, color="tab:blue",
                     label=f"leader {axis}")
        axes[0].plot(t, [num(r[f"follower_{axis}_m"]) for r in run], style, color="tab:orange",
                     label=f"follower {axis}")
    axes[0].set_ylabel("position [m]")
    axes[0].legend(ncol=3, fontsize=8)
    axes[0].set_title(title)
    axes[1].plot(t, [100 * num(r["err_z_m"]) for r in run], color="tab:red")
    axes[1].set_ylabel("Err_z = z_L - z_F [cm]")
    axes[1].set_xlabel("time t [s]")
    fig.tight_layout()
    save(fig, d, "trajectories")


def waveforms(d, runs):
    """Figs. 16 and 17: Err_z with the fixed gain and with the schedule."""
    fig, axes = plt.subplots(1, 2, figsize=SIZE, sharey=False)
    for (mass, kind), run in sorted(runs.items()):
        ax = axes[0 if kind == "fixed" else 1]
        ax.plot([num(r["t_s"]) for r in run], [100 * num(r["err_z_m"]) for r in run],
                label=f"mP = {mass:g} kg")
    axes[0].set_title("fixed gain")
    axes[1].set_title("gain schedule")
    for ax in axes:
        ax.set_xlabel("time t [s]")
        ax.legend()
    axes[0].set_ylabel("Err_z [cm]")
    fig.tight_layout()
    save(fig, d, "waveforms")


def heatmap(d, sweep, table):
    """Peak |Err_z| over the whole (mass, P_Z) grid, with the refined optimum."""
    masses = sorted({num(r["mass_kg"]) for r in sweep})
    gains = sorted({num(r["pz_rpm_per_N"]) for r in sweep})
    grid = {(num(r["mass_kg"]), num(r["pz_rpm_per_N"])): num(r["err_m"]) for r in sweep}
    z = [[100 * grid.get((m, g), math.nan) for m in masses] for g in gains]
    fig, ax = plt.subplots(figsize=SIZE)
    if len(masses) > 1 and len(gains) > 1:
        image = ax.pcolormesh(masses, gains, z, shading="nearest", cmap="magma_r",
                              norm=matplotlib.colors.LogNorm())
        fig.colorbar(image, ax=ax, label="peak |Err_z| [cm]")
    ok = [r for r in table if r["pz_opt_rpm_per_N"]]
    ax.plot([num(r["mass_kg"]) for r in ok], [num(r["pz_opt_rpm_per_N"]) for r in ok], "o-",
            color="tab:cyan", label="refined optimum")
    ax.set_xlabel("payload mass mP [kg]")
    ax.set_ylabel("follower vertical gain P_Z [rpm/N]")
    ax.set_title("Peak height error over the grid")
    ax.legend()
    save(fig, d, "heatmap")


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: plot.py DIR\n")
        return 2
    d = sys.argv[1]
    sweep = read(d, "sweep.csv")
    table = read(d, "table.csv")
    err_vs_pz(d, sweep, table)
    pz_opt_vs_mass(d, table, read(d, "schedule_curve.csv"), read(d, "article_table2.csv"))
    membership(d, read(d, "membership.csv"))
    runs = {}
    for name in sorted(os.listdir(d)):
        if name.startswith("timeseries_") and name.endswith(".csv"):
            _, mass, kind = name[:-4].split("_")
            runs[(float(mass.rstrip("kg")), kind)] = read(d, name)
    heaviest = max(m for m, _ in runs)
    trajectories(d, runs[(heaviest, "schedule")],
                 f"Leader and follower, mP = {heaviest:g} kg, scheduled P_Z")
    waveforms(d, runs)
    heatmap(d, sweep, table)
    print(f"matplotlib {matplotlib.__version__}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
