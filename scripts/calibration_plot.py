#!/usr/bin/python3
"""Figures of a `tandemtune calibrate` folder: the cost along each parameter (profile.csv) and each
target's measured against simulated values (residuals.csv), one panel per time-series signal in its
unit above its residuals' autocorrelation (autocorrelation.csv), as figures/<name>.png and .svg. Prints
one line per figure written. A figure path that exists and is not a regular file is refused before
anything is drawn (exit 2); each figure is written with plot.py's atomic writer (a temporary beside
it, renamed over it)."""
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot import check_outputs, fail, plt, save  # noqa: E402

FIGURES = ["profile", "fit"]


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(folder):
    profile = read(os.path.join(folder, "profile.csv"))
    residuals = read(os.path.join(folder, "residuals.csv"))
    check_outputs(folder, FIGURES)
    params = list(dict.fromkeys(r["param"] for r in profile))
    cols = min(4, len(params))
    nrows = (len(params) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(4 * cols, 3.0 * nrows), squeeze=False)
    for ax in axes.flat[len(params):]:
        ax.set_visible(False)
    for ax, p in zip(axes.flat, params):
        rows = [r for r in profile if r["param"] == p]
        x = [float(r["value"]) for r in rows]
        ax.plot(x, [float(r["cost"]) for r in rows], "o-")
        if min(x) > 0 and max(x) / min(x) > 20:  # a log-scaled parameter's points
            ax.set_xscale("log")
        ax.set_xlabel(p)
        ax.set_ylabel("cost ½Σr²")
        ax.set_yscale("log")
        ax.grid(True, alpha=0.3)
    fig.suptitle("Cost along each parameter, the others at the estimate")
    fig.tight_layout()
    save(fig, folder, "profile")
    # One panel per sweep or table target, and one per signal of each time series, in its unit;
    # under a signal's panel, its residuals' autocorrelation with the ±1.96/√n band of white noise.
    acf = read(os.path.join(folder, "autocorrelation.csv"))
    panels = []
    for kind, name in dict.fromkeys((r["target"], r["file"]) for r in residuals):
        rows = [r for r in residuals if r["target"] == kind and r["file"] == name]
        if kind == "timeseries":
            for signal in dict.fromkeys(r["gain_or_signal"] for r in rows):
                panels.append((kind, name, signal, [r for r in rows if r["gain_or_signal"] == signal]))
        else:
            panels.append((kind, name, None, rows))
    series = any(signal is not None for _, _, signal, _ in panels)
    fig, axes = plt.subplots(2 if series else 1, len(panels), figsize=(4.5 * len(panels), 6.4 if series else 3.4),
                             squeeze=False)
    for col, (kind, name, signal, rows) in enumerate(panels):
        ax = axes[0][col]
        if signal is not None:
            unit = signal_unit(signal)
            t = [float(r["mass_kg_or_t_s"]) for r in rows]
            ax.plot(t, [float(r["measured"]) for r in rows], ".", ms=2, label="measured")
            ax.plot(t, [float(r["simulated"] or "nan") for r in rows], "-", label="simulated")
            ax.set_xlabel("t [s]")
            ax.set_ylabel(f"{signal} [{unit}]")
            ax.set_title(f"{signal}: {os.path.basename(name)}", fontsize=9)
            below = axes[1][col]
            lags = [r for r in acf if r["file"] == name and r["signal"] == signal]
            if lags:
                below.bar([int(r["lag"]) for r in lags], [float(r["autocorrelation"]) for r in lags], width=0.8)
                band = 1.96 / len(rows) ** 0.5
                below.axhspan(-band, band, color="0.85", zorder=0, label="±1.96/√n (white)")
                below.legend(fontsize=7)
            below.set_xlabel("lag [samples]")
            below.set_ylabel(f"autocorrelation of {signal}'s residual")
            below.grid(True, alpha=0.3)
        else:
            x = [float(r["mass_kg_or_t_s"] if kind == "table" else r["gain_or_signal"]) for r in rows]
            ax.plot(x, [float(r["measured"]) for r in rows], "o", label="measured")
            ax.plot(x, [float(r["simulated"] or "nan") for r in rows], "x-", label="simulated")
            ax.set_xlabel("payload mass [kg]" if kind == "table" else "P_Z [rpm/N]")
            ax.set_ylabel("optimum gain" if kind == "table" else "metric [m]")
            ax.set_title(f"{kind}: {os.path.basename(name)}", fontsize=9)
            if series:
                axes[1][col].set_visible(False)
        ax.legend(fontsize=7)
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save(fig, folder, "fit")


# A signal's unit from the suffix simulate gives its name (err_z_m, contact_force_z_N, leader_vx_mps).
UNITS = {"m": "m", "N": "N", "rad": "rad", "mps": "m/s", "rpm": "rpm", "Nm": "N·m"}


def signal_unit(signal):
    return UNITS.get(signal.rsplit("_", 1)[-1], "-")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        fail("usage: calibration_plot.py FOLDER")
    main(sys.argv[1])
