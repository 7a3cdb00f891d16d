#include "tandemtune/engine/acceptance.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "tandemtune/core/internal/hash.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/optimize/tuning_limits.hpp"

namespace tandemtune {

std::string AcceptanceReasons(const ValidationRow& row, const PointResult& schedule,
                              const Scenario& scenario) {
  const AcceptanceParams& a = scenario.acceptance;
  const MetricKind metric = scenario.tuning.metric;
  std::vector<std::string> phrases;
  if (row.status_schedule != RunStatus::kOk) {
    phrases.push_back(fmt::format("its nominal run ends {}", ToString(row.status_schedule)));
  }
  const std::string judged = AggregatedMetricLabel(scenario.tuning);
  const char* unit = MetricUnit(metric);
  if (std::isfinite(row.err_schedule)) {
    if (row.err_schedule > a.max_error) {
      phrases.push_back(fmt::format("{} {:.4g} {} > acceptance.max_error {} {}", judged,
                                    row.err_schedule, unit, a.max_error, unit));
    }
  } else if (schedule.samples > 0) {
    phrases.push_back(fmt::format("{} of {} samples end ok: the {} is not finite",
                                  schedule.samples_ok, schedule.samples, judged));
  }
  // Every sample must end ok, also where the aggregate stays finite (a quantile below the
  // failures).
  if (std::isfinite(row.err_schedule) && schedule.samples_ok < schedule.samples) {
    phrases.push_back(fmt::format("{} of {} samples do not end ok",
                                  schedule.samples - schedule.samples_ok, schedule.samples));
  }
  // docs/model.md §12 (M59): growth judged where the last quarter's error is more than round-off.
  const Metrics& m = schedule.metrics;
  if (row.status_schedule == RunStatus::kOk && EnvelopeGrows(m, a)) {
    phrases.push_back(
        fmt::format("its error's envelope grows by {:.3g} over the horizon's last quarter > "
                    "acceptance.max_growth {}",
                    m.growth, a.max_growth));
  }
  if (row.hover == HoverVerdict::kUnstable) {
    phrases.push_back(
        fmt::format("unstable at hover (a mode at Re λ = {:+.3g} 1/s)", row.hover_rightmost));
  }
  std::string out;
  for (const std::string& p : phrases) out += (out.empty() ? "" : "; ") + p;
  return out;
}

AcceptanceSummary SummarizeAcceptance(std::span<const ValidationRow> rows, const Scenario& scenario,
                                      const ScheduleSet& set) {
  const ScheduleModel& model = set.gains.front();
  AcceptanceSummary s;
  s.limits = scenario.acceptance;
  s.judged_label = AggregatedMetricLabel(scenario.tuning);
  s.unit = MetricUnit(scenario.tuning.metric);
  s.domain_min = model.domain_min;
  s.domain_max = model.domain_max;
  s.by_unit = model.input_unit;
  s.model_hash = ModelHash(set);
  for (const ValidationRow& row : rows) {
    if (!row.in_domain) {
      ++s.outside;
      continue;
    }
    ++s.judged;
    s.passed_values += row.passed ? 1 : 0;
    s.untrusted_hover += row.hover == HoverVerdict::kUntrusted ? 1 : 0;
    if (row.opt_status == RowStatus::kOk && std::isfinite(row.err_opt)) {
      ++s.compared;
      s.near_optimum += row.near_opt ? 1 : 0;
    }
    if (!row.passed) s.failures.push_back({row.by, row.reasons});
    // The worst judged error; a case without a finite one is the worst of all.
    const double e = std::isfinite(row.err_schedule) ? row.err_schedule : HUGE_VAL;
    if (!(e <= s.worst_error)) {
      s.worst_error = e;
      s.worst_error_at = row.by;
    }
  }
  if (std::isinf(s.worst_error)) s.worst_error = std::numeric_limits<double>::quiet_NaN();
  s.passed = s.judged > 0 && s.passed_values == s.judged;
  return s;
}

std::string AcceptanceJson(const AcceptanceSummary& s) {
  nlohmann::json failures = nlohmann::json::array();
  for (const AcceptanceFailure& f : s.failures) {
    failures.push_back({{"value", f.by}, {"reasons", f.reasons}});
  }
  const auto number = [](double v) -> nlohmann::json {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  const nlohmann::json j = {{"passed", s.passed},
                            {"judged_values", s.judged},
                            {"passed_values", s.passed_values},
                            {"outside_domain", s.outside},
                            {"domain", {s.domain_min, s.domain_max}},
                            {"domain_unit", s.by_unit},
                            {"judged", s.judged_label},
                            {"unit", s.unit},
                            {"worst_error", number(s.worst_error)},
                            {"worst_error_at", number(s.worst_error_at)},
                            {"untrusted_hover", s.untrusted_hover},
                            {"limits",
                             {{"max_error", s.limits.max_error},
                              {"max_tilt_rad", s.limits.max_tilt},
                              {"max_growth", s.limits.max_growth},
                              {"min_progress", s.limits.min_progress}}},
                            {"relative",
                             {{"ratio", s.limits.relative_ratio},
                              {"floor", s.limits.relative_floor},
                              {"near_optimum", s.near_optimum},
                              {"compared", s.compared}}},
                            {"failures", failures},
                            {"model_hash", s.model_hash}};
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string ModelHash(const ScheduleModel& model) {
  return HashText(ModelToJson(model));
}

std::string ModelHash(const ScheduleSet& set) {
  return HashText(SetToJson(set));  // a set of one gain writes its model's file
}

std::string ParseAcceptanceSummary(std::string_view text, AcceptanceSummary* out) {
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded() || !doc.is_object()) return "not a JSON object";
  const auto it = doc.find("acceptance");
  if (it == doc.end() || !it->is_object())
    return "no \"acceptance\" object (not a validation's summary)";
  const nlohmann::json& a = *it;
  AcceptanceSummary s;
  const auto count = [&](const char* key, std::size_t* v) -> std::string {
    const auto f = a.find(key);
    if (f == a.end() || !f->is_number_unsigned()) {
      return fmt::format("acceptance.{}: expected a count", key);
    }
    *v = f->get<std::size_t>();
    return {};
  };
  const auto passed = a.find("passed");
  if (passed == a.end() || !passed->is_boolean())
    return "acceptance.passed: expected true or false";
  s.passed = passed->get<bool>();
  for (const auto& [key, v] :
       {std::pair{"judged_values", &s.judged}, std::pair{"passed_values", &s.passed_values},
        std::pair{"outside_domain", &s.outside}}) {
    if (std::string p = count(key, v); !p.empty()) return p;
  }
  const auto domain = a.find("domain");
  if (domain == a.end() || !domain->is_array() || domain->size() != 2 ||
      !(*domain)[0].is_number() || !(*domain)[1].is_number()) {
    return "acceptance.domain: expected [lo, hi]";
  }
  s.domain_min = (*domain)[0].get<double>();
  s.domain_max = (*domain)[1].get<double>();
  const auto unit = a.find("domain_unit");
  const auto hash = a.find("model_hash");
  if (unit == a.end() || !unit->is_string()) return "acceptance.domain_unit: expected a text";
  if (hash == a.end() || !hash->is_string()) return "acceptance.model_hash: expected a text";
  s.by_unit = unit->get<std::string>();
  s.model_hash = hash->get<std::string>();
  if (s.passed_values > s.judged || s.passed != (s.judged > 0 && s.passed_values == s.judged)) {
    return "acceptance: counts that do not give its verdict";
  }
  *out = std::move(s);
  return {};
}

std::string AcceptanceHeadline(const AcceptanceSummary& s, const std::string& what) {
  if (s.judged == 0) {
    return fmt::format("not judged: no {} inside the schedule's domain [{}, {}] {}", what,
                       s.domain_min, s.domain_max, s.by_unit);
  }
  if (s.passed) {
    return fmt::format("passed at all {} {} inside the schedule's domain", s.judged, what);
  }
  return fmt::format("FAILED at {} of {} {} inside the schedule's domain",
                     s.judged - s.passed_values, s.judged, what);
}

}  // namespace tandemtune
