#include "report.hpp"

#include <fmt/format.h>

#include <cmath>

#include "article_data.hpp"
#include "tandemtune/refine.hpp"
#include "tandemtune/simulator.hpp"
#include "tandemtune/ts_fit.hpp"

namespace tandemtune::cli {
namespace {

bool Near(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

std::string Cm(double metres) {
  return std::isfinite(metres) ? fmt::format("{:.2f}", 100 * metres) : "–";
}
std::string Gain(double g) {
  return std::isfinite(g) ? fmt::format("{:.2f}", g) : "–";
}

const char* Caption(const std::string& figure) {
  if (figure.find("err_vs_pz") != std::string::npos) {
    return "Peak |Err_z| against P_Z for several payload masses; circles mark the refined optimum "
           "(the article's Fig. 8).";
  }
  if (figure.find("pz_opt_vs_mass") != std::string::npos) {
    return "P_Z,opt against the payload mass: grid optimum, NLopt refinement, the fitted schedule "
           "and "
           "the article's Table 2 (Figs. 9, 11).";
  }
  if (figure.find("membership") != std::string::npos) {
    return "Membership functions of the fitted schedule (Fig. 10).";
  }
  if (figure.find("trajectories") != std::string::npos) {
    return "Leader and follower positions and Err_z for one run with the scheduled gain (Figs. 13, "
           "14).";
  }
  if (figure.find("waveforms") != std::string::npos) {
    return "Err_z with the fixed gain and with the schedule (Figs. 16, 17).";
  }
  if (figure.find("heatmap") != std::string::npos) {
    return "Peak |Err_z| over the whole (mass, P_Z) grid, logarithmic colours, with the refined "
           "optimum.";
  }
  return "";
}

}  // namespace

std::string MakeReport(const ReportInputs& in) {
  const GridJob& job = *in.table_job;
  const std::vector<double>& masses = job.grid.axes()[0].values;
  const std::vector<double>& gains = job.grid.axes()[1].values;
  const std::vector<TableRow>& rows = in.table->refined.rows;
  const TsModel& model = *in.model;
  const TsFitReport& fit = model.fit;
  std::string r = fmt::format(
      "# tandemtune report\n\n"
      "Produced by `{}` (tandemtune {}). Every file named here is in this folder.\n\n",
      in.command, TANDEMTUNE_VERSION);

  // Summary.
  const ValidationRow& heavy = in.validation->rows.back();
  r += "## Summary\n\n";
  r += fmt::format(
      "- Adaptation table: {} masses × {} gains ({} closed-loop runs), refined with NLopt "
      "([table.csv](table.csv), [sweep.csv](sweep.csv)).\n",
      masses.size(), gains.size(), job.grid.size());
  r += fmt::format(
      "- Schedule: {} rules, training RMSE {:.4f} rpm/N, max |error| {:.4f}, leave-one-out "
      "RMSE {:.4f} ([model.json](model.json); flight code: [pz_schedule.hpp](pz_schedule.hpp), "
      "[schedule.fis](schedule.fis), [schedule.fll](schedule.fll)).\n",
      model.rules.size(), fit.rmse, fit.max_abs_error, fit.loo_rmse);
  r += fmt::format("- Validation at {} masses ([validate.csv](validate.csv)): {}",
                   in.validation->rows.size(),
                   in.validation->verdict.substr(0, in.validation->verdict.find('\n') + 1));
  r += fmt::format(
      "- At {} kg the fixed gain P_Z = {} gives a peak |Err_z| of {} cm, the schedule {} cm.\n\n",
      heavy.mass, in.fixed_pz, Cm(heavy.err_fixed), Cm(heavy.err_schedule));

  // Table 1.
  r += "## Table 1: peak |Err_z| against P_Z at 5 kg\n\n";
  std::size_t five = masses.size();
  for (std::size_t i = 0; i < masses.size(); ++i) five = Near(masses[i], 5.0) ? i : five;
  if (five == masses.size()) {
    r += "5 kg is not among this run's masses.\n\n";
  } else {
    r += "| P_Z [rpm/N] | this run [cm] | article [cm] |\n|---|---|---|\n";
    for (std::size_t j = 0; j < gains.size(); ++j) {
      std::string article = "";
      for (const auto& a : article::kTable1)
        article = Near(a.pz_rpm_per_N, gains[j]) ? fmt::format("{}", a.err_cm) : article;
      r += fmt::format("| {:g} | {} | {} |\n", gains[j],
                       Cm(in.table->sweep.points[five * gains.size() + j].objective), article);
    }
    r += "\n";
  }

  // Table 2.
  r += "## Table 2: the optimal gain per payload mass\n\n"
       "| mP [kg] | grid P_Z [rpm/N] | refined P_Z,opt [rpm/N] | peak \\|Err_z\\| at P_Z,opt [cm] "
       "| status | "
       "schedule [rpm/N] | article P_Z,opt [rpm/N] |\n|---|---|---|---|---|---|---|\n";
  for (const TableRow& row : rows) {
    std::string article = "";
    for (const auto& a : article::kTable2)
      article = Near(a.mass_kg, row.mass) ? fmt::format("{}", a.pz_opt_rpm_per_N) : article;
    const bool ok = row.status == RowStatus::kOk || row.status == RowStatus::kAtBound;
    r += fmt::format("| {:g} | {} | {} | {} | {} | {} | {} |\n", row.mass,
                     ok ? Gain(row.pz_grid) : "–", ok ? Gain(row.pz_opt) : "–",
                     ok ? Cm(row.err_opt) : "–", ToString(row.status),
                     Gain(model.Evaluate(row.mass)), article);
  }
  r += "\n";

  // Table 3.
  r += fmt::format(
      "## Table 3: the fixed gain against the optimum and the schedule\n\n"
      "| mP [kg] | err at P_Z = {} [cm] | article [cm] | P_Z,opt [rpm/N] | article | err at "
      "P_Z,opt [cm] | article [cm] | schedule P_Z [rpm/N] | err with the schedule [cm] |\n"
      "|---|---|---|---|---|---|---|---|---|\n",
      in.fixed_pz);
  for (const auto& a : article::kTable3) {
    for (const ValidationRow& v : in.validation->rows) {
      if (!Near(v.mass, a.mass_kg)) continue;
      r += fmt::format("| {:g} | {} | {} | {} | {} | {} | {} | {} | {} |\n", v.mass,
                       Cm(v.err_fixed), a.err_fixed_cm, Gain(v.pz_opt), a.pz_opt_rpm_per_N,
                       Cm(v.err_opt), a.err_min_cm, Gain(v.pz_schedule), Cm(v.err_schedule));
    }
  }
  r += fmt::format(
      "\nThe article's fixed gain is 200 rpm/N. The full validation, {} masses: "
      "[validate.csv](validate.csv).\n\n",
      in.validation->rows.size());

  // Fit.
  r += fmt::format(
      "## The fitted schedule\n\n"
      "{} rules ({} membership functions) on {} points of [table.csv](table.csv), domain "
      "[{}, {}] kg. Training RMSE {:.4f} rpm/N, max |error| {:.4f} rpm/N, leave-one-out RMSE "
      "{:.4f} rpm/N; Ceres: {} iterations, {}, best of {} starts.\n\n"
      "| rule | shape | a [kg] | b [kg] | c [kg] | slope [rpm/N/kg] | intercept [rpm/N] |\n"
      "|---|---|---|---|---|---|---|\n",
      model.rules.size(), fit.membership, fit.points, model.domain_min, model.domain_max, fit.rmse,
      fit.max_abs_error, fit.loo_rmse, fit.iterations, fit.termination, fit.starts);
  for (const TsRule& rule : model.rules) {
    const char* shape =
        rule.premise.shape == MembershipFunction::Shape::kLeftShoulder    ? "left shoulder"
        : rule.premise.shape == MembershipFunction::Shape::kRightShoulder ? "right shoulder"
                                                                          : "triangle";
    r +=
        fmt::format("| {} | {} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} |\n", rule.label, shape,
                    rule.premise.a, rule.premise.b, rule.premise.c, rule.slope, rule.intercept);
  }
  r += "\n## Figures\n\n";
  for (const std::string& f : in.plots->figures) {
    const std::string svg = f.substr(0, f.size() - 4) + ".svg";
    r += fmt::format("![{}]({})\n\n{} ([SVG]({}))\n\n", Caption(f), f, Caption(f), svg);
  }
  r += fmt::format(
      "## Scenario\n\nThe effective scenario "
      "([scenario.yaml](scenario.yaml)):\n\n```yaml\n{}```\n\n",
      in.scenario_yaml);
  r += fmt::format(
      "## Reproduce\n\n```sh\n{}\n```\n\nOr step by step:\n\n```sh\n"
      "tandemtune table --masses <masses> --pz <gains> --out table.csv\n"
      "tandemtune fit --table table.csv --out model.json\n"
      "tandemtune export --model model.json --header pz_schedule.hpp --fis schedule.fis --fll "
      "schedule.fll\n"
      "tandemtune validate --model model.json --out validate.csv\n"
      "tandemtune plot --dir .\n```\n\n"
      "Built with: tandemtune {}, compiler {}, SUNDIALS {}, NLopt {}, Ceres {}, Eigen {}, fmt "
      "{}.{}.{}; "
      "figures drawn with matplotlib {}. The result files are byte-identical for any thread "
      "count.\n",
      in.command, TANDEMTUNE_VERSION, __VERSION__, SundialsVersion(), NloptVersion(),
      CeresVersion(), EigenVersion(), FMT_VERSION / 10000, FMT_VERSION / 100 % 100,
      FMT_VERSION % 100, in.plots->matplotlib);
  return r;
}

}  // namespace tandemtune::cli
