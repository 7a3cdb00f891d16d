"""The article's two figures from Python: Err_z against P_Z per payload mass (Table 1, every mass)
and the fitted schedule through the refined optima (Table 2).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/schedule_figure.py [out.png]
"""
import os
import sys
import time

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import tandemtune as tt

out = sys.argv[1] if len(sys.argv) > 1 else "out/python/schedule_figure.png"
os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
start = time.monotonic()
table = tt.table(tt.Scenario())                 # the default grid: 21 masses x 35 gains, refined
model = tt.fit(table)                           # the six-rule Takagi-Sugeno schedule
print("table and fit in %.2f s" % (time.monotonic() - start))

sweep, best = table.sweep_records, table.records
fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
for mass in [0.5, 1, 2, 3, 4, 5]:
    at = sweep["mass_kg"] == mass
    left.plot(sweep["pz_rpm_per_N"][at], 100 * sweep["err_m"][at], label="%g kg" % mass)
left.set(xlabel="P_Z [rpm/N]", ylabel="peak |Err_z| [cm]", yscale="log", title="Err_z against P_Z")
left.legend(title="payload")
masses = np.linspace(*model.domain, 200)
ok = best["status"] == "ok"
right.plot(best["mass_kg"][ok], best["pz_opt_rpm_per_N"][ok], "o", label="refined optimum")
right.plot(best["mass_kg"][~ok], best["pz_opt_rpm_per_N"][~ok], "x", label="at the grid's end, left out")
right.plot(masses, model(masses), "-", label="schedule (rmse %.2f rpm/N)" % model.fit_reports[0]["rmse"])
right.set(xlabel="payload mass [kg]", ylabel="P_Z [rpm/N]", title="The gain schedule")
right.legend()
fig.tight_layout()
fig.savefig(out, dpi=120)
print("wrote", out)
