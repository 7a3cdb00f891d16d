#!/usr/bin/python3
"""Figures of a `tandemtune run` folder, with matplotlib from Debian (python3-matplotlib).

Usage: plot.py DIR
Reads the run's CSV files in DIR (fixed names, written by `tandemtune run`) and writes
DIR/figures/<name>.png and .svg. Prints one line per figure. A missing or malformed input, or a
figure path that exists and is not a regular file, is refused before anything is drawn: one line
"error: ..." on stderr and exit code 2. Each figure is written to a temporary file created beside it
(mkstemp, never through a planted symlink) and renamed over it.
"""
import csv
import json
import math
import os
import stat
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Fixed metadata so that the same data give the same files (docs/reliability.md: figures are best effort).
plt.rcParams.update({
    "svg.hashsalt": "tandemtune",
    "svg.fonttype": "none",  # text stays text: searchable, and what the labels say can be checked
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
})
SIZE = (8.0, 5.0)  # inches; 800 x 500 pixels at 100 dpi
FIGURES = ["err_vs_pz", "pz_opt_vs_mass", "membership", "trajectories", "waveforms", "heatmap",
           "robust_fan", "robust_optimum", "robust_validation"]
# The tuning metric's column in sweep.csv for the nominal run of each point (docs/robust.md).
NOMINAL_COLUMN = {"peak_abs": "peak_abs_m", "rms": "rms_m", "iae": "iae_m_s", "final_abs": "final_m"}
CASES = (("fixed", "fixed gain", "tab:red"), ("schedule", "schedule", "tab:blue"),
         ("opt", "per-mass optimum", "tab:green"))
MAX_BYTES = 512 << 20  # the largest CSV file read


def fail(message):
    sys.stderr.write(f"error: {message}\n")
    sys.exit(2)


def shown(text):
    """Text from a file, safe to print on one line."""
    text = text.encode("unicode_escape").decode("ascii")
    return text if len(text) <= 60 else text[:60] + "..."


# What the labels say and which columns hold what (plot.json, written by `tandemtune run` or
# `tandemtune plot --model`): the tuning metric's name, unit and column, the scheduling variable
# ("by") and the gain with their columns and axis labels, and whether the scenario is the
# article's (only then are the article's numbers drawn beside the run's).
LABELS = {}
LABEL_TYPES = (("metric_label", str), ("metric_unit", str), ("metric_column", str),
               ("by_column", str), ("by_label", str), ("gain_column", str), ("gain_stem", str),
               ("gain_unit", str), ("gain_label", str), ("article_scenario", bool),
               ("fixed", (int, float)))
NUMERIC = {}   # columns that must hold numbers (empty allowed where a run had no result)
REQUIRED = {}  # columns that may never be empty


def column(kind):
    """A column of the table or the schedule curve: '<gain stem>_<kind>_<gain unit>'."""
    return f"{LABELS['gain_stem']}_{kind}_{LABELS['gain_unit']}"


def define_columns():
    by, gain, err = LABELS["by_column"], LABELS["gain_column"], LABELS["metric_column"]
    err_opt = "err_opt_" + err[len("err_"):]
    LABELS["err_opt_column"] = err_opt
    # P* = 1/(4 sqrt(kF g m)) is drawn only where it means something: P_Z scheduled on mass.
    LABELS["p_star"] = by == "mass_kg" and gain == "pz_rpm_per_N"
    curve = [by, column("schedule")] + (["pz_star_rpm_per_N"] if LABELS["p_star"] else [])
    NUMERIC.update({
        "sweep.csv": [by, gain, err],
        "table.csv": [by, column("grid"), column("opt"), err_opt],
        "schedule_curve.csv": curve,
        "membership.csv": [by],
        "article_table2.csv": ["mass_kg", "pz_opt_rpm_per_N"],
    })
    REQUIRED.update({
        "sweep.csv": [by, gain],
        "table.csv": [by],
        "schedule_curve.csv": curve,
        "membership.csv": [by],
        "article_table2.csv": ["mass_kg", "pz_opt_rpm_per_N"],
    })


def metric_axis():
    """The metric's axis label in centimetres."""
    unit = "cm*s" if LABELS["metric_unit"] == "m*s" else "cm"
    return f"{LABELS['metric_label']} [{unit}]"


def read_labels(directory):
    path = os.path.join(directory, "plot.json")
    if not os.path.isfile(path):
        fail(f"{shown(path)}: missing")
    try:
        with open(path, encoding="utf-8") as f:
            labels = json.load(f)
    except (ValueError, OSError) as e:
        fail(f"{shown(path)}: not valid JSON ({shown(str(e))})")
    if not isinstance(labels, dict):
        fail(f"{shown(path)}: not a JSON object")
    for key, kind in LABEL_TYPES:
        if not isinstance(labels.get(key), kind):
            fail(f"{shown(path)}: {key}: missing or of the wrong type")
    LABELS.update(labels)
    define_columns()


def read(directory, name, numeric=None, required=None):
    """The rows of one CSV input, checked: the columns are there, every row has every cell, and the
    numeric columns hold finite numbers (or nothing, where allowed)."""
    path = os.path.join(directory, name)
    base = name if not name.startswith("timeseries_") else "timeseries"
    numeric = NUMERIC.get(base, []) if numeric is None else numeric
    required = REQUIRED.get(base, []) if required is None else required
    if not os.path.isfile(path):
        fail(f"{shown(path)}: missing")
    if os.path.getsize(path) > MAX_BYTES:
        fail(f"{shown(path)}: larger than {MAX_BYTES >> 20} MiB")
    with open(path, newline="", encoding="utf-8", errors="replace") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if not header:
            fail(f"{shown(path)}: no header row")
        for column in numeric:
            if column not in header:
                fail(f"{shown(path)}: line 1: missing column '{column}'")
        rows = []
        for line, cells in enumerate(reader, start=2):
            if not cells:
                continue
            if len(cells) != len(header):
                fail(f"{shown(path)}: line {line}: has {len(cells)} cells, the header {len(header)}")
            row = dict(zip(header, cells))
            for column in numeric:
                cell = row[column].strip()
                if cell == "" and column not in required:
                    continue
                try:
                    value = float(cell)
                except ValueError:
                    fail(f"{shown(path)}: line {line}: {column}: expected a number, got '{shown(cell)}'")
                if not math.isfinite(value):
                    fail(f"{shown(path)}: line {line}: {column}: must be a finite number")
            rows.append(row)
    if not rows:
        fail(f"{shown(path)}: no data rows")
    return rows


def num(text):
    return float(text) if text not in ("", None) else math.nan


def profile(sweep):
    """A run that tuned further gains beside the gain (plot.json's further_gains) has one sweep row
    per (value, gain, further gains): keep, per (value, gain), the row with the smallest metric, the
    best the further gains give there, so that every figure over the gain reads one curve."""
    further = LABELS.get("further_gains") or []
    if not further:
        return sweep
    by, gain, err = LABELS["by_column"], LABELS["gain_column"], LABELS["metric_column"]
    best = {}
    for row in sweep:
        key = (num(row[by]), num(row[gain]))
        value = num(row[err])
        if key not in best or (math.isfinite(value) and not value >= num(best[key][err])):
            best[key] = row
    return list(best.values())


def check_outputs(directory, names=FIGURES):
    """Every figure path is a regular file or does not exist yet (a symlink counts as its target)."""
    out = os.path.join(directory, "figures")
    if os.path.lexists(out) and not os.path.isdir(out):
        fail(f"{shown(out)}: exists and is not a folder")
    for name in names:
        for ext in (".png", ".svg"):
            path = os.path.join(out, name + ext)
            if os.path.lexists(path):
                if not os.path.exists(path):
                    fail(f"{shown(path)}: is a symlink to a missing file")
                if not stat.S_ISREG(os.stat(path).st_mode):
                    fail(f"{shown(path)}: exists and is not a regular file; figures are written only "
                         "to regular files")


def write_atomically(fig, path, fmt, metadata):
    target = os.path.realpath(path) if os.path.islink(path) else path
    folder, name = os.path.split(target)
    fd, temporary = tempfile.mkstemp(prefix=f".{name}.tandemtune-{os.getpid()}-", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format=fmt, metadata=metadata)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(temporary, 0o644)
        os.replace(temporary, target)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def check_figure(out):
    """OUT.png and its .svg, checked before anything is read or drawn: each a regular file or
    nothing yet (a symlink to a missing file refused), in a folder that exists."""
    for target in (out, out[:-4] + ".svg"):
        if os.path.lexists(target):
            if not os.path.exists(target):
                fail(f"{target}: is a symlink to a missing file")
            if not stat.S_ISREG(os.stat(target).st_mode):
                fail(f"{target}: exists and is not a regular file")
        folder = os.path.dirname(os.path.realpath(target) if os.path.islink(target) else target)
        if not os.path.isdir(folder or "."):
            fail(f"{target}: its folder does not exist")


def read_rows(path, columns, what, max_bytes=64 << 20):
    """The rows of a CSV that `what` writes, its header first, read bounded: one line "error: ..."
    and exit 2 when it is no readable file, larger than max_bytes, has no header or lacks one of
    `columns`."""
    if not os.path.isfile(path):
        fail(f"{path}: not a readable file")
    if os.path.getsize(path) > max_bytes:
        fail(f"{path}: larger than {max_bytes >> 20} MiB")
    with open(path, newline="", encoding="utf-8-sig", errors="replace") as f:
        rows = list(csv.reader(f))
    if not rows or not rows[0]:
        fail(f"{path}: no header row")
    for column in columns:
        if column not in rows[0]:
            fail(f"{path}: line 1: missing column '{column}' (not a CSV of {what})")
    return rows


def cell_number(path, line, column, cell, finite=False, empty_nan=False):
    """A cell as a number; with `empty_nan` an empty cell is NaN; with `finite` it must be finite.
    Anything else: one line "error: ..." naming the file, line and column, and exit 2."""
    cell = cell.strip()
    if cell == "" and empty_nan:
        return math.nan
    try:
        value = float(cell)
    except ValueError:
        fail(f"{path}: line {line}: {drawable(column)}: expected a number, got '{drawable(cell)}'")
    if finite and not math.isfinite(value):
        fail(f"{path}: line {line}: {drawable(column)}: must be a finite number")
    return value


def figure_main(script, draw):
    """The command line of a one-figure script, `SCRIPT OUT.png A.csv`: the paths checked, then
    draw(out, csv), then OUT.png printed."""
    if len(sys.argv) != 3 or not sys.argv[1].endswith(".png"):
        fail(f"usage: {script} OUT.png A.csv")
    out = sys.argv[1]
    check_figure(out)  # every output path checked before anything is read or drawn
    draw(out, sys.argv[2])
    print(out)


def save_figure(fig, out):
    """OUT.png and its .svg, each written atomically, and the figure closed."""
    write_atomically(fig, out, "png", {"Software": None})
    write_atomically(fig, out[:-4] + ".svg", "svg", {"Date": None, "Creator": None})
    plt.close(fig)


def drawable(value):
    """A string from a file, safe to draw: one line, no mathtext, at most 40 characters."""
    value = value.encode("unicode_escape").decode("ascii").replace("$", r"\$")
    return value if len(value) <= 40 else value[:40] + "..."


def save(fig, directory, name):
    out = os.path.join(directory, "figures")
    os.makedirs(out, exist_ok=True)
    write_atomically(fig, os.path.join(out, name + ".png"), "png", {"Software": None})
    write_atomically(fig, os.path.join(out, name + ".svg"), "svg", {"Date": None, "Creator": None})
    plt.close(fig)
    print(f"figures/{name}.png")


def value_label(v):
    """One value of the scheduling variable, for a legend: 'mP = 4 kg', 'vehicle.mass = 1.2 kg'."""
    name, _, unit = LABELS["by_label"].partition(" [")
    name = "mP" if LABELS["by_column"] == "mass_kg" else name
    return f"{name} = {v:g} {unit.rstrip(']')}"


def short(label):
    """An axis label without its unit: 'P_Z [rpm/N]' -> 'P_Z'."""
    return label.partition(" [")[0]


def err_vs_pz(d, sweep, table):
    """Fig. 8: the tuning metric against the gain for several values, minima marked."""
    by, gain, err = LABELS["by_column"], LABELS["gain_column"], LABELS["metric_column"]
    fig, ax = plt.subplots(figsize=SIZE)
    values = sorted({num(r[by]) for r in sweep})
    shown = [m for i, m in enumerate(values) if i % max(1, len(values) // 6) == 0 or m == values[-1]]
    opt = {num(r[by]): r for r in table}
    cmap = plt.get_cmap("viridis")
    for i, m in enumerate(shown):
        rows = [r for r in sweep if num(r[by]) == m]
        color = cmap(i / max(1, len(shown) - 1))
        ax.plot([num(r[gain]) for r in rows], [100 * num(r[err]) for r in rows],
                color=color, marker=".", label=value_label(m))
        if m in opt and opt[m][column("opt")]:
            ax.plot(num(opt[m][column("opt")]), 100 * num(opt[m][LABELS["err_opt_column"]]), "o",
                    color=color, markeredgecolor="black", markersize=8)
    ax.set_xlabel(f"follower gain {LABELS['gain_label']}")
    ax.set_ylabel(metric_axis())
    ax.set_title(f"{LABELS['metric_label']} against {short(LABELS['gain_label'])} "
                 "(circles: refined optimum)")
    ax.legend()
    save(fig, d, "err_vs_pz")


def pz_opt_vs_mass(d, table, curve, article):
    """Figs. 9 and 11: P_Z,opt against mass: grid, refined, the fitted TS curve and P*; the article's
    Table 2 only for the article's scenario."""
    by = LABELS["by_column"]
    fig, ax = plt.subplots(figsize=SIZE)
    ok = [r for r in table if r[column("opt")]]
    ax.plot([num(r[by]) for r in ok], [num(r[column("grid")]) for r in ok], "s",
            color="0.6", label="grid optimum")
    ax.plot([num(r[by]) for r in ok], [num(r[column("opt")]) for r in ok], "o",
            color="tab:blue", label="refined optimum (NLopt)")
    ax.plot([num(r[by]) for r in curve], [num(r[column("schedule")]) for r in curve],
            "-", color="tab:red", label="fitted Takagi-Sugeno schedule")
    if LABELS["p_star"]:
        ax.plot([num(r[by]) for r in curve], [num(r["pz_star_rpm_per_N"]) for r in curve],
                "--", color="tab:green", label="P* = 1/(4 sqrt(kF g m))")
    if article:
        ax.plot([num(r["mass_kg"]) for r in article], [num(r["pz_opt_rpm_per_N"]) for r in article],
                "x", color="black", label="article, Table 2")
    name, _, unit = LABELS["gain_label"].partition(" [")
    by_name = short(LABELS["by_label"])
    ax.set_xlabel(LABELS["by_label"])
    ax.set_ylabel(f"optimal gain {name},opt [{unit}")
    ax.set_title(f"Optimal follower gain against {by_name} "
                 f"(minimising {LABELS['metric_label']})")
    ax.legend()
    save(fig, d, "pz_opt_vs_mass")


def membership(d, mf):
    """Fig. 10: the membership functions of the fitted schedule."""
    fig, ax = plt.subplots(figsize=SIZE)
    by = LABELS["by_column"]
    names = [k for k in mf[0].keys() if k != by]
    x = [num(r[by]) for r in mf]
    for n in names:
        ax.plot(x, [num(r[n]) for r in mf], label=n)
    ax.set_xlabel(LABELS["by_label"])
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
                label=value_label(mass))
    axes[0].set_title(f"fixed {short(LABELS['gain_label'])} = {LABELS['fixed']:g}")
    axes[1].set_title("gain schedule")
    for ax in axes:
        ax.set_xlabel("time t [s]")
        ax.legend()
    axes[0].set_ylabel("Err_z [cm]")
    fig.tight_layout()
    save(fig, d, "waveforms")


def heatmap(d, sweep, table):
    """The tuning metric over the whole (scheduling variable, gain) grid, with the refined optimum."""
    by, gain, err = LABELS["by_column"], LABELS["gain_column"], LABELS["metric_column"]
    masses = sorted({num(r[by]) for r in sweep})
    gains = sorted({num(r[gain]) for r in sweep})
    grid = {(num(r[by]), num(r[gain])): num(r[err]) for r in sweep}
    z = [[100 * grid.get((m, g), math.nan) for m in masses] for g in gains]
    fig, ax = plt.subplots(figsize=SIZE)
    if len(masses) > 1 and len(gains) > 1:
        image = ax.pcolormesh(masses, gains, z, shading="nearest", cmap="magma_r",
                              norm=matplotlib.colors.LogNorm())
        fig.colorbar(image, ax=ax, label=metric_axis())
    ok = [r for r in table if r[column("opt")]]
    ax.plot([num(r[by]) for r in ok], [num(r[column("opt")]) for r in ok], "o-",
            color="tab:cyan", label="refined optimum")
    ax.set_xlabel(LABELS["by_label"])
    ax.set_ylabel(f"follower gain {LABELS['gain_label']}")
    ax.set_title(f"{LABELS['metric_label']} over the grid")
    ax.legend()
    save(fig, d, "heatmap")


def robust_fan(d, fan):
    """Err_z over the Monte Carlo samples: the nominal run and the samples' quantile bands."""
    t = [num(r["t_s"]) for r in fan]
    band = {q: [100 * num(r[f"err_z_{q}_m"]) for r in fan] for q in ("p05", "p25", "p50", "p75", "p95")}
    fig, ax = plt.subplots(figsize=SIZE)
    ax.fill_between(t, band["p05"], band["p95"], color="tab:blue", alpha=0.2, label="5-95 %")
    ax.fill_between(t, band["p25"], band["p75"], color="tab:blue", alpha=0.4, label="25-75 %")
    ax.plot(t, band["p50"], color="tab:blue", label="median")
    ax.plot(t, [100 * num(r["err_z_nominal_m"]) for r in fan], "k--", label="nominal model")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("Err_z [cm]")
    value = LABELS.get("fan_value")
    where = f", {value_label(value)}" if isinstance(value, (int, float)) else ""
    ax.set_title(f"Err_z over {LABELS.get('samples', '?')} samples{where}, scheduled "
                 f"{short(LABELS['gain_label'])}")
    ax.legend()
    save(fig, d, "robust_fan")


def robust_optimum(d, sweep, table):
    """The gain that minimises the nominal model's metric, against the one that minimises the
    objective over the samples."""
    by, gain, err = LABELS["by_column"], LABELS["gain_column"], LABELS["metric_column"]
    nominal = NOMINAL_COLUMN.get(LABELS["metric"])
    best = {}
    for r in sweep:
        m, g = num(r[by]), num(r[gain])
        v = abs(num(r[nominal])) if nominal in r else math.nan
        if math.isfinite(v) and (m not in best or v < best[m][1]):
            best[m] = (g, v)
    fig, ax = plt.subplots(figsize=SIZE)
    masses = sorted(best)
    ax.plot(masses, [best[m][0] for m in masses], "s--", color="tab:gray",
            label=f"nominal model ({LABELS.get('nominal_label', '?')}, grid)")
    ok = [r for r in table if r[column("opt")]]
    ax.plot([num(r[by]) for r in ok], [num(r[column("opt")]) for r in ok], "o-", color="tab:blue",
            label=f"objective: {LABELS.get('objective', '?')} over the samples (refined)")
    ax.set_xlabel(LABELS["by_label"])
    ax.set_ylabel(f"optimal {LABELS['gain_label']}")
    ax.set_title("Nominal against robust optimum")
    ax.legend()
    save(fig, d, "robust_optimum")


def robust_validation(d, validate):
    """The validation's distributions: each case's 95th percentile, with its median-to-worst band."""
    by = LABELS["by_column"]
    err = LABELS["metric_column"][len("err_"):]
    fig, ax = plt.subplots(figsize=SIZE)
    x = [num(r[by]) for r in validate]
    # Each case its own marker and dash, the schedule drawn last and on top: where the schedule
    # and the optimum coincide, the optimum's line shows through the schedule's open markers.
    styles = {"fixed": ("s", "-", 5, 2), "opt": ("o", "--", 7, 3), "schedule": ("x", ":", 7, 4)}
    for case, label, colour in sorted(CASES, key=lambda c: styles[c[0]][3]):
        cols = [f"err_{case}_{q}_{err}" for q in ("median", "p95", "worst")]
        if not all(c in validate[0] for c in cols):
            continue
        median, p95, worst = ([100 * num(r[c]) for r in validate] for c in cols)
        marker, dash, size, order = styles[case]
        ax.fill_between(x, median, worst, color=colour, alpha=0.12, zorder=order - 1)
        ax.plot(x, p95, marker=marker, linestyle=dash, color=colour, ms=size, mfc="none",
                zorder=order, label=f"{label}: 95th percentile (band: median to worst)")
    ax.set_yscale("log")
    ax.set_xlabel(LABELS["by_label"])
    unit = "cm*s" if LABELS["metric_unit"] == "m*s" else "cm"
    ax.set_ylabel(f"{LABELS.get('nominal_label', LABELS['metric_label'])} of the samples [{unit}]")
    ax.set_title(f"Validation over {LABELS.get('samples', '?')} samples")
    ax.legend()
    save(fig, d, "robust_validation")


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: plot.py DIR\n")
        return 2
    d = sys.argv[1]
    # Every input is read and checked, and every output path checked, before anything is drawn.
    check_outputs(d)
    read_labels(d)
    sweep = profile(read(d, "sweep.csv"))
    table = read(d, "table.csv")
    curve = read(d, "schedule_curve.csv")
    article = read(d, "article_table2.csv") if LABELS["article_scenario"] else []
    mf = read(d, "membership.csv")
    runs = {}
    for name in sorted(os.listdir(d)):
        if name.startswith("timeseries_") and name.endswith(".csv"):
            parts = name[:-4].split("_")
            if len(parts) != 3 or parts[2] not in ("fixed", "schedule"):
                continue
            try:
                mass = float(parts[1][:-2] if parts[1].endswith("kg") else parts[1])
            except ValueError:
                continue
            runs[(mass, parts[2])] = read(d, name, ["t_s", "err_z_m", "leader_z_m", "follower_z_m"],
                                          ["t_s", "err_z_m"])
    if not runs:
        fail(f"{shown(d)}: no timeseries_<value>_<fixed|schedule>.csv")
    err_vs_pz(d, sweep, table)
    pz_opt_vs_mass(d, table, curve, article)
    membership(d, mf)
    heaviest = max(m for m, _ in runs)
    trajectories(d, runs[(heaviest, "schedule")],
                 f"Leader and follower, {value_label(heaviest)}, scheduled "
                 f"{short(LABELS['gain_label'])}")
    waveforms(d, runs)
    heatmap(d, sweep, table)
    # Monte Carlo runs (docs/robust.md): the fan chart, the two optima and the validation's spread.
    if os.path.isfile(os.path.join(d, "robust_fan.csv")):
        quantiles = [f"err_z_{q}_m" for q in ("p05", "p25", "p50", "p75", "p95")]
        robust_fan(d, read(d, "robust_fan.csv", ["t_s", "err_z_nominal_m"] + quantiles, ["t_s"]))
        robust_optimum(d, sweep, table)
        if os.path.isfile(os.path.join(d, "validate.csv")):
            robust_validation(d, read(d, "validate.csv", [LABELS["by_column"]], [LABELS["by_column"]]))
    print(f"matplotlib {matplotlib.__version__}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
