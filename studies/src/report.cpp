#include "tandemtune/studies/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "article_data.hpp"
#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/core/version.hpp"
#include "tandemtune/fit/ts_fit.hpp"
#include "tandemtune/optimize/refine.hpp"

namespace tandemtune {
namespace {

bool Near(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

// A metric value in centimetres (cm·s for the IAE), two decimals; "–" for none.
std::string Cm(double metres) {
  return std::isfinite(metres) ? fmt::format("{:.2f}", 100 * metres) : "–";
}
std::string Gain(double g) {
  return std::isfinite(g) ? fmt::format("{:.2f}", g) : "–";
}

// How the report names the tuning metric and its unit in centimetres.
struct MetricWords {
  std::string label;  ///< "peak |Err_z|"
  std::string cm;     ///< "cm" or "cm·s"
};

// The label is the metric as the objective aggregates it (the 95th percentile of ... over the
// samples, under a robust objective): what the tables' error columns hold.
MetricWords WordsFor(const TuningParams& tuning) {
  return {AggregatedMetricLabel(tuning), tuning.metric == MetricKind::kIae ? "cm·s" : "cm"};
}

// The label in a Markdown table cell: its bars escaped.
std::string MarkdownCell(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string Caption(const std::string& figure, const MetricWords& w, bool article) {
  if (figure.find("err_vs_pz") != std::string::npos) {
    return fmt::format(
        "{} against P_Z for several payload masses; circles mark the refined optimum{}.", w.label,
        article ? " (the article's Fig. 8)" : "");
  }
  if (figure.find("pz_opt_vs_mass") != std::string::npos) {
    return fmt::format(
        "P_Z,opt (minimising {}) against the payload mass: grid optimum, NLopt refinement, the "
        "fitted schedule and P* = 1/(4√(kF g m)){}.",
        w.label, article ? ", with the article's Table 2 as crosses (Figs. 9, 11)" : "");
  }
  if (figure.find("membership") != std::string::npos) {
    return fmt::format("Membership functions of the fitted schedule{}.",
                       article ? " (Fig. 10)" : "");
  }
  if (figure.find("trajectories") != std::string::npos) {
    return fmt::format(
        "Leader and follower positions and Err_z for one run with the scheduled gain{}.",
        article ? " (Figs. 13, 14)" : "");
  }
  if (figure.find("waveforms") != std::string::npos) {
    return fmt::format("Err_z with the fixed gain and with the schedule{}.",
                       article ? " (Figs. 16, 17)" : "");
  }
  if (figure.find("robust_fan") != std::string::npos) {
    return "Err_z with the schedule at the heaviest payload: the nominal model, and the median and "
           "the 25–75 % and 5–95 % bands over the Monte Carlo samples.";
  }
  if (figure.find("robust_optimum") != std::string::npos) {
    return fmt::format(
        "The gain that minimises {} on the nominal model (grid), against the one that minimises "
        "the objective over the samples (refined).",
        w.label);
  }
  if (figure.find("robust_validation") != std::string::npos) {
    return "The validation's distributions: each case's 95th percentile over the samples, with "
           "the band from its median to its worst sample.";
  }
  if (figure.find("heatmap") != std::string::npos) {
    return fmt::format(
        "{} over the whole (mass, P_Z) grid, logarithmic colours, with the refined optimum.",
        w.label);
  }
  return "";
}

// The masses of Table 3: the article's (5, 4.5, 4 kg) where they were validated and the scenario is
// the article's; otherwise three of the run's: the heaviest, the middle and the lightest.
std::vector<double> Table3Masses(const std::vector<ValidationRow>& rows, bool article) {
  std::vector<double> masses;
  if (article) {
    for (const auto& a : article::kTable3) {
      for (const ValidationRow& v : rows) {
        if (Near(v.by, a.mass_kg)) masses.push_back(v.by);
      }
    }
  }
  if (masses.empty() && !rows.empty()) {
    for (std::size_t i : {rows.size() - 1, rows.size() / 2, std::size_t{0}}) {
      if (std::find(masses.begin(), masses.end(), rows[i].by) == masses.end()) {
        masses.push_back(rows[i].by);
      }
    }
  }
  return masses;
}

}  // namespace

std::string ShellQuote(const std::string& text) {
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string_view("_./:=,+-@%").find(c) != std::string_view::npos;
  });
  if (plain) return text;
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

namespace {

// The table's point at (mass i, gain j); in a table of several gains, the best of the further
// gains there (the smallest finite objective), as the figures draw it.
const PointResult& PointAt(const ReportInputs& in, std::size_t i, std::size_t j) {
  const auto& axes = in.table_job->grid.axes();
  std::size_t inner = 1;
  for (std::size_t a = 2; a < axes.size(); ++a) inner *= axes[a].values.size();
  const std::size_t first = (i * axes[1].values.size() + j) * inner;
  const PointResult* best = &in.table->points[first];
  for (std::size_t k = 1; k < inner; ++k) {
    const PointResult& p = in.table->points[first + k];
    if (std::isfinite(p.objective) && !(p.objective >= best->objective)) best = &p;
  }
  return *best;
}

// A validation row's acceptance in a table cell: pass, outside (the domain), or FAIL and why.
std::string AcceptanceCell(const ValidationRow& v) {
  if (!v.in_domain) return "outside the domain";
  return v.passed ? "pass" : "**FAIL**: " + MarkdownCell(v.reasons);
}

// docs/robust.md: the samples, the nominal against the robust optimum, and the validation's
// distributions.
std::string RobustnessSection(const ReportInputs& in, const MetricWords& w) {
  const Scenario& scenario = *in.scenario;
  const TuningParams& t = scenario.tuning;
  const GridJob& job = *in.table_job;
  const std::vector<double>& gains = job.grid.axes()[1].values;
  std::string spreads;
  for (const std::string& key : DifferingKeys(scenario, Scenario{})) {
    if (key.rfind("uncertainty.", 0) == 0 || key.rfind("disturbance.", 0) == 0) {
      spreads += fmt::format("{}`{}`", spreads.empty() ? "" : ", ", key);
    }
  }
  std::string r = fmt::format(
      "## Robustness\n\n"
      "Every point ran the nominal model and {} Monte Carlo samples of the truth (seed {}; "
      "docs/robust.md){}. The table minimises **{}** of {} over the samples (a failed sample "
      "counts as +∞). A sample's controllers keep the design; with a mass estimate, its "
      "schedule is flown at the mass it is told.\n\n",
      scenario.monte_carlo.samples, scenario.monte_carlo.seed,
      spreads.empty() ? "" : ", differing in " + spreads, ObjectiveLabel(t), MetricLabel(t.metric));
  r += fmt::format(
      "| mP [kg] | nominal P_Z,opt (grid) [rpm/N] | nominal {0} there [{1}] | P_Z,opt of the "
      "objective [rpm/N] | objective there [{1}] | status |\n|---|---|---|---|---|---|\n",
      MarkdownCell(MetricLabel(t.metric)), w.cm);
  const std::vector<TableRow>& rows = in.table->rows;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    double best_gain = std::nan(""), best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < gains.size(); ++j) {
      const PointResult& p = PointAt(in, i, j);
      if (p.status != RunStatus::kOk) continue;
      const double v = p.metrics.Get(t.metric);
      if (v < best) best = v, best_gain = gains[j];
    }
    const TableRow& row = rows[i];
    const bool ok = HasOptimum(row.status);
    r += fmt::format("| {} | {} | {} | {} | {} | {} |\n", row.by,
                     std::isfinite(best_gain) ? Gain(best_gain) : "–",
                     std::isfinite(best_gain) ? Cm(best) : "–", ok ? Gain(row.gain_opt) : "–",
                     ok ? Cm(row.err_opt) : "–", ToString(row.status));
  }
  r += fmt::format(
      "\nThe validation over the samples ({} per case), {} in {}: median / 95th percentile / "
      "worst, and the schedule's acceptance (docs/model.md §12).\n\n| mP [kg] | fixed P_Z = {} | "
      "schedule | per-mass optimum | acceptance |\n|---|---|---|---|---|\n",
      scenario.monte_carlo.samples, MetricLabel(t.metric), w.cm, in.fixed_pz);
  const auto spread = [](const SampleSpread& s) {
    return fmt::format("{} / {} / {}", Cm(s.median), Cm(s.p95), Cm(s.worst));
  };
  for (const ValidationRow& v : in.validation->rows) {
    r += fmt::format("| {} | {} | {} | {} | {} |\n", v.by, spread(v.fixed_samples),
                     spread(v.schedule_samples), spread(v.opt_samples), AcceptanceCell(v));
  }
  return r + "\n";
}

// docs/model.md §5: how far the refined optima lie from P*, and whether that is "follows" (within
// kFollowsPStar) or only "differs by up to".
constexpr double kFollowsPStar = 0.05;

std::string PStarSentence(const Scenario& scenario, const std::vector<TableRow>& rows) {
  double worst = 0.0;
  std::size_t compared = 0;
  for (const TableRow& row : rows) {
    if (row.status != RowStatus::kOk) continue;
    Scenario s = scenario;
    s.payload.mass = row.by;
    const double star = AccelerationMatchingGain(s);
    worst = std::max(worst, std::abs(row.gain_opt - star) / star);
    ++compared;
  }
  if (compared == 0) {
    return "at no mass does the optimum lie inside the gain range, so none is compared with P*";
  }
  const std::string at = fmt::format("at the {} {} where it lies inside the gain range (Table 2)",
                                     compared, compared == 1 ? "mass" : "masses");
  if (worst <= kFollowsPStar) {
    return fmt::format("the optimum follows it, within {:.1f} % {} (\"follows\": within {:.0f} %)",
                       100 * worst, at, 100 * kFollowsPStar);
  }
  return fmt::format("the optimum differs from it by up to {:.1f} % {}", 100 * worst, at);
}

// "What to fly" (docs/robust.md): the law and its settings as this scenario sets them, the
// schedule and its files, and the comparison with the nominal tuning and the article's law.
std::string WhatToFlySection(const ReportInputs& in, const MetricWords& w) {
  const Scenario& s = *in.scenario;
  // The follower's settings where they differ from the article's, the law's own settings and
  // the pre-flight routine whatever their values, and the rotor bounds the law flies within.
  const std::string own = fmt::format("follower.{}.", ToString(s.follower.law));
  const std::vector<std::string> differing = DifferingKeys(s, Scenario{});
  std::string settings;
  for (const ParameterInfo& p : ScenarioParameters()) {
    const std::string key(p.key);
    const bool differs = std::find(differing.begin(), differing.end(), key) != differing.end();
    const bool shown = key.starts_with(own) ||
                       (key.starts_with("preflight.") && s.preflight.hover > 0.0) ||
                       (differs && key != "follower.law" &&
                        (key.starts_with("follower.") || key.starts_with("grip.") ||
                         key.starts_with("vehicle.rotor_")));
    if (!shown) continue;
    const bool unit = p.type != ParamType::kChoice && p.unit != "-" && !p.unit.empty();
    settings += fmt::format("{}`{}` = {}{}", settings.empty() ? "" : ", ", key,
                            FormatValue(p, p.get(s)), unit ? fmt::format(" {}", p.unit) : "");
  }
  std::string r = "## What to fly\n\n";
  r += fmt::format(
      "- **The law**: `{}` on the {} coupling{}; {}.\n", ToString(s.follower.law),
      ToString(s.simulation.coupling),
      HasBeam(s.simulation.coupling) ? fmt::format(", {} grips", ToString(s.grip.kind)) : "",
      settings.empty() ? "every follower setting the article's" : settings);
  std::string gains = "P_Z";
  if (in.set != nullptr) {
    for (std::size_t k = 1; k < in.set->gains.size(); ++k) {
      gains += fmt::format("{} `{}`", k + 1 == in.set->gains.size() ? " and" : ",",
                           in.set->gains[k].output_key);
    }
  }
  r += fmt::format(
      "- **The schedule**: {} over {} on [{}, {}] kg ([model.json](model.json)); flight code "
      "[pz_schedule.hpp](pz_schedule.hpp), [schedule.fis](schedule.fis), "
      "[schedule.fll](schedule.fll). **Acceptance: {}.**\n",
      gains, FliesEstimatedMass(s) ? "the mass the follower reads or is told" : "the payload mass",
      in.model->domain_min, in.model->domain_max,
      AcceptanceHeadline(in.validation->acceptance, "masses"));
  if (in.fly == nullptr || in.fly->rows.empty()) {
    return r + (IsMonteCarlo(s) ? "- The run tunes the nominal objective (`tuning.objective: "
                                  "nominal`), so the schedule is the nominal tuning; the samples' "
                                  "spread is in the Robustness section.\n\n"
                                : "- The run's world is the nominal one: the schedule is the "
                                  "nominal tuning.\n\n");
  }
  r += fmt::format(
      "- **Against the alternatives**, {} [{}] in this run's world (its samples) unless said: "
      "the schedule, the gain tuned on the nominal world (no model error, no disturbance) flown "
      "here, and the article's law as the article tuned it (the embedded scenario's optimum) "
      "flown here.\n\n"
      "| mP [kg] | schedule P_Z | schedule | schedule, nominal world | nominal tuning P_Z | "
      "nominal tuning | article's law P_Z | article's law |\n|---|---|---|---|---|---|---|---|\n",
      MarkdownCell(w.label), w.cm);
  for (const WhatToFlyRow& row : in.fly->rows) {
    r += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", row.mass,
                     Gain(row.schedule_gain), Cm(row.schedule_world), Cm(row.schedule_nominal),
                     Gain(row.nominal_gain), Cm(row.nominal_world), Gain(row.article_gain),
                     Cm(row.article_world));
  }
  return r + "\n";
}

// report.md's first lines (docs/model.md §12): what the schedule was tuned on — the coupling, the
// law, the grips — and its acceptance outcome; on the paper coupling, that its vehicles never
// touch the beam.
std::string WhatWasTuned(const Scenario& s, const ValidateJobResult& validation,
                         const std::string& study) {
  const bool physical = s.simulation.coupling == Coupling::kPhysical;
  std::string r = fmt::format(
      "**Tuned on** the {} coupling{}, follower law `{}`{}. **Acceptance: {}** "
      "(`acceptance.*`: {} within {} {}{}, the error's envelope growing by at most {}, the "
      "leader covering {:.3g} % of its reference, stable at hover).\n\n",
      ToString(s.simulation.coupling),
      physical ? fmt::format(" (a rigid beam held by {} grips)", ToString(s.grip.kind)) : "",
      ToString(s.follower.law),
      IsMonteCarlo(s) ? fmt::format(", objective {}", ObjectiveLabel(s.tuning)) : "",
      AcceptanceHeadline(validation.acceptance, "masses"), validation.acceptance.judged_label,
      s.acceptance.max_error, MetricUnit(s.tuning.metric),
      physical ? fmt::format(", the beam within {:.3g}°", s.acceptance.max_tilt * 180.0 / M_PI)
               : "",
      s.acceptance.max_growth, 100.0 * s.acceptance.min_progress);
  if (!physical) {
    r += "> **The vehicles do not touch the beam here.** On the paper coupling the follower is "
         "handed the leader's net force (docs/model.md §4): this schedule says how the article's "
         "model behaves, not whether a real beam is carried. The physical study, "
         "`" +
         study +
         "`, says which law "
         "carries one (docs/physical.md).\n\n";
  }
  return r;
}

}  // namespace

std::string MakeReport(const ReportInputs& in) {
  const GridJob& job = *in.table_job;
  const Scenario& scenario = *in.scenario;
  const std::vector<double>& masses = job.grid.axes()[0].values;
  const std::vector<double>& gains = job.grid.axes()[1].values;
  const std::vector<TableRow>& rows = in.table->rows;
  const ScheduleModel& model = *in.model;
  const TsFitReport& fit = model.fit;
  const MetricKind metric = scenario.tuning.metric;
  const MetricWords w = WordsFor(scenario.tuning);
  // The article's numbers are peak values for its own scenario: shown only where they measure the
  // same thing as this run.
  const std::vector<std::string> differing = DifferingKeys(scenario, Scenario{});
  const bool article = differing.empty();
  const bool article_peaks = article && metric == MetricKind::kPeakAbs;

  std::string r = "# tandemtune report\n\n";
  r += WhatWasTuned(scenario, *in.validation, in.recipe.study);
  r += WhatToFlySection(in, w);
  if (!article) {
    std::string keys;
    for (std::size_t i = 0; i < differing.size() && i < 12; ++i) {
      keys += fmt::format("{}`{}`", i == 0 ? "" : ", ", differing[i]);
    }
    if (differing.size() > 12) keys += ", …";
    r += fmt::format(
        "> **Not the article's scenario.** This run's scenario differs from the embedded paper "
        "scenario in {} {} ({}), so the article's published numbers measure something else: this "
        "report leaves them out.\n\n",
        differing.size(), differing.size() == 1 ? "key" : "keys", keys);
  }
  r += fmt::format(
      "Produced by tandemtune {}. Every file named here is in this folder. The tuning metric is "
      "**{}** (`tuning.metric: {}`), in {}{}.\n\n",
      kVersion, MetricLabel(metric), ToString(metric), w.cm,
      scenario.tuning.objective == ObjectiveKind::kNominal
          ? ""
          : fmt::format("; its tables give the {}", w.label));

  // Summary.
  const ValidationRow& heavy = in.validation->rows.back();
  r += "## Summary\n\n";
  r += fmt::format(
      "- Adaptation table: {} masses × {} gains ({} closed-loop runs), refined with NLopt "
      "([table.csv](table.csv), [sweep.csv](sweep.csv)).\n",
      masses.size(), gains.size(), job.grid.size());
  r += fmt::format(
      "- Schedule: {} rules on {} points, domain [{}, {}] kg, training RMSE {:.4f} rpm/N, max "
      "|error| {:.4f}, leave-one-out RMSE {:.4f} ([model.json](model.json); flight code: "
      "[pz_schedule.hpp](pz_schedule.hpp), [schedule.fis](schedule.fis), "
      "[schedule.fll](schedule.fll)).\n",
      model.rules.size(), fit.points, model.domain_min, model.domain_max, fit.rmse,
      fit.max_abs_error, fit.loo_rmse);
  r += fmt::format("- Validation at {} masses ([validate.csv](validate.csv)):\n",
                   in.validation->rows.size());
  for (std::size_t start = 0, end;
       (end = in.validation->verdict.find('\n', start)) != std::string::npos; start = end + 1) {
    r += "  - " + in.validation->verdict.substr(start, end - start) + "\n";
  }
  r += fmt::format(
      "- At {} kg the fixed gain P_Z = {} gives a {} of {} {}, the schedule {} {}.\n\n", heavy.by,
      in.fixed_pz, w.label, Cm(heavy.err_fixed), w.cm, Cm(heavy.err_schedule), w.cm);

  // Why the numbers differ from the article's, and what does carry over.
  const std::string pstar = PStarSentence(scenario, rows);
  if (article) {
    r += fmt::format(
        "## Why these numbers differ from the article's\n\n"
        "The article's inner loops are \"tuned expertly\" and their gains are not published, nor "
        "are its rotor model and some admittance parameters; this model designs its attitude "
        "gains from the plant (docs/model.md §2), so its absolute errors differ from the "
        "article's. What carries over is the shape: for each mass the error falls to one minimum "
        "and rises again (the follower lags below it and leads above), and the optimum falls "
        "with the payload. P* = 1/(4√(kF g m)) is the gain at which the follower's acceleration "
        "response to the beam's pull matches the leader's: {}; the article's optima lie below P* "
        "at heavy payloads (95 against 114 rpm/N at 5 kg).\n\n",
        pstar);
  } else {
    r += fmt::format("P* = 1/(4√(kF g m)) (docs/model.md §5): {}.\n\n", pstar);
  }

  // Table 1: the metric against P_Z at one mass (5 kg, the article's, when in the run).
  // (For the article's scenario its own 5 kg, else the heaviest payload.)
  std::size_t t1 = masses.size() - 1;
  for (std::size_t i = 0; i < masses.size() && article; ++i) t1 = Near(masses[i], 5.0) ? i : t1;
  const bool t1_article = article_peaks && Near(masses[t1], 5.0);
  r += fmt::format("## Table 1: {} against P_Z at {} kg\n\n", w.label, masses[t1]);
  r += fmt::format("| P_Z [rpm/N] | {} [{}] |{}\n|---|---|{}\n", MarkdownCell(w.label), w.cm,
                   t1_article ? " article, peak \\|Err_z\\| [cm] |" : "", t1_article ? "---|" : "");
  for (std::size_t j = 0; j < gains.size(); ++j) {
    std::string a;
    if (t1_article) {
      for (const auto& row : article::kTable1)
        a = Near(row.pz_rpm_per_N, gains[j]) ? fmt::format(" {} |", row.err_cm) : a;
      if (a.empty()) a = "  |";
    }
    r += fmt::format("| {} | {} |{}\n", gains[j], Cm(PointAt(in, t1, j).error), a);
  }
  r += "\n";

  // Table 2.
  r += fmt::format(
      "## Table 2: the optimal gain per payload mass\n\n"
      "P* = 1/(4√(kF g m)) with m = mQ + mP/2 (docs/model.md §5). `at_bound`: the optimum lies at "
      "or beyond the end of the gain range, so P_Z,opt there is only a bound; the fit {}.\n\n"
      "| mP [kg] | grid P_Z [rpm/N] | refined P_Z,opt [rpm/N] | {} at P_Z,opt [{}] | status | "
      "schedule [rpm/N] | P* [rpm/N] |{}\n|---|---|---|---|---|---|---|{}\n",
      in.keep_at_bound ? "keeps those rows" : "leaves those rows out", MarkdownCell(w.label), w.cm,
      article ? " article P_Z,opt [rpm/N] |" : "", article ? "---|" : "");
  for (const TableRow& row : rows) {
    std::string a;
    if (article) {
      for (const auto& t : article::kTable2)
        a = Near(t.mass_kg, row.by) ? fmt::format(" {} |", t.pz_opt_rpm_per_N) : a;
      if (a.empty()) a = "  |";
    }
    const bool ok = HasOptimum(row.status);
    Scenario s = scenario;
    s.payload.mass = row.by;
    r += fmt::format("| {} | {} | {} | {} | {} | {} | {} |{}\n", row.by,
                     ok ? Gain(row.gain_grid) : "–", ok ? Gain(row.gain_opt) : "–",
                     ok ? Cm(row.error_opt) : "–", ToString(row.status),
                     Gain(model.Evaluate(row.by)), Gain(AccelerationMatchingGain(s)), a);
  }
  r += "\n";

  // Table 3.
  const std::vector<ValidationRow>& vrows = in.validation->rows;
  r += fmt::format(
      "## Table 3: the fixed gain against the optimum and the schedule\n\n"
      "| mP [kg] | {0} at P_Z = {1} [{2}] |{3} P_Z,opt [rpm/N] |{4} {0} at P_Z,opt [{2}] |{5} "
      "schedule P_Z [rpm/N] | {0} with the schedule [{2}] | acceptance |\n",
      MarkdownCell(w.label), in.fixed_pz, w.cm, article_peaks ? " article [cm] |" : "",
      article_peaks ? " article |" : "", article_peaks ? " article [cm] |" : "");
  r += article_peaks ? "|---|---|---|---|---|---|---|---|---|---|\n"
                     : "|---|---|---|---|---|---|---|\n";
  for (double m : Table3Masses(vrows, article)) {
    for (const ValidationRow& v : vrows) {
      if (!Near(v.by, m)) continue;
      std::string a1, a2, a3;
      for (const auto& a : article::kTable3) {
        if (article_peaks && Near(a.mass_kg, m)) {
          a1 = fmt::format(" {} |", a.err_fixed_cm);
          a2 = fmt::format(" {} |", a.pz_opt_rpm_per_N);
          a3 = fmt::format(" {} |", a.err_min_cm);
        }
      }
      if (article_peaks && a1.empty()) a1 = a2 = a3 = "  |";
      r += fmt::format("| {} | {} |{} {}{} |{} {} |{} {} | {} | {} |\n", v.by, Cm(v.err_fixed), a1,
                       Gain(v.opt), v.opt_status == RowStatus::kAtBound ? " (at_bound)" : "", a2,
                       Cm(v.err_opt), a3, Gain(v.schedule), Cm(v.err_schedule), AcceptanceCell(v));
    }
  }
  r += fmt::format(
      "\nThe full validation, {} masses, each with its acceptance: "
      "[validate.csv](validate.csv).\n\n",
      vrows.size());

  if (IsMonteCarlo(scenario)) r += RobustnessSection(in, w);

  // Fit.
  r += fmt::format(
      "## The fitted schedule\n\n"
      "{} rules ({} membership functions) on {} points of [table.csv](table.csv), domain "
      "[{}, {}] kg. Training RMSE {:.4f} rpm/N, max |error| {:.4f} rpm/N, leave-one-out RMSE "
      "{:.4f} rpm/N ({}); Ceres: {} iterations, {}, best of {} starts.\n\n"
      "| rule | shape | a [kg] | b [kg] | c [kg] | slope [rpm/N/kg] | intercept [rpm/N] |\n"
      "|---|---|---|---|---|---|---|\n",
      model.rules.size(), fit.membership, fit.points, model.domain_min, model.domain_max, fit.rmse,
      fit.max_abs_error, fit.loo_rmse, fit.loo_method, fit.iterations, fit.termination, fit.starts);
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
  if (!in.plots->problem.empty()) {
    r += fmt::format(
        "No figures were drawn: {}. The results above do not depend on them; "
        "`tandemtune plot` draws them from this folder.\n\n",
        in.plots->problem);
  }
  for (const std::string& f : in.plots->figures) {
    const std::string svg = f.substr(0, f.size() - 4) + ".svg";
    const std::string caption = Caption(f, w, article);
    r += fmt::format("![{}]({})\n\n{} ([SVG]({}))\n\n", caption, f, caption, svg);
  }
  r += fmt::format(
      "## Scenario\n\nThe effective scenario, every `{}` applied "
      "([scenario.yaml](scenario.yaml)):\n\n```yaml\n{}```\n\n",
      Field("set"), ScenarioToYaml(scenario));
  r +=
      "## Reproduce\n\nFrom a folder holding a copy of [scenario.yaml](scenario.yaml):\n\n```sh\n" +
      in.recipe.command +
      "\n```\n\nOr step by step, into the current folder (the same table.csv and model.json):\n\n"
      "```sh\n";
  for (const std::string& c : in.recipe.steps) r += c + "\n";
  r += fmt::format(
      "```\n\n"
      "Built with: tandemtune {}, compiler {}, SUNDIALS {}, NLopt {}, Ceres {}, Eigen {}, fmt "
      "{}.{}.{}; figures drawn with matplotlib {}. The result files are byte-identical for any "
      "thread count.\n",
      kVersion, __VERSION__, SundialsVersion(), NloptVersion(), CeresVersion(), EigenVersion(),
      FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100, in.plots->matplotlib);
  return r;
}

}  // namespace tandemtune
