// A follower law defined outside the library, to show what adding one takes: this header and one
// registration line (parts_test.cpp). The article's admittance law (AdmittanceLaw) with an integral
// of the vertical admittance error added to the collective: Δω_F += k_I ∫ e_z dt, k_I = r P_Z
// [rpm/(N·s)], r its own setting (the scenario key follower.test_integral.ratio [1/s], default
// 0.2). States: the force law's nine, then ∫ e_z [N·s]; its own signal, that integral.
#pragma once

#include <cstddef>
#include <string_view>
#include <vector>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/follower_law.hpp"

namespace tandemtune::test_parts {

struct IntegralLaw {
  static constexpr std::string_view kName = "test_integral";
  static constexpr std::size_t kStates = dynamics::AdmittanceLaw::kStates + 1;
  static constexpr std::size_t kIntegral = dynamics::AdmittanceLaw::kStates;
  static constexpr bool kReadsFarEnd = false;
  static constexpr bool kNeedsBeam = false;
  static constexpr PartSetting kSettings[] = {
      {"ratio", "1/s", "r = k_I / P_Z, the integral's gain over the proportional one", 0.0, 100.0,
       false, false, 0.2}};

  /// Its own signal in the time series: the integral it feeds back.
  static void AddSignals(std::vector<SignalInfo>& signals) {
    signals.push_back({"integral_err_z_Ns", "N*s"});
  }
  static std::size_t WriteSignals(const Model&, const double* law, double* out) {
    out[0] = law[kIntegral];
    return 1;
  }

  static void Initialize(const Model& m, double* law) {
    dynamics::AdmittanceLaw::Initialize(m, law);
    law[kIntegral] = 0.0;
  }

  template <class T, class P>
  static dynamics::AttitudeCommand<T> Command(const ModelT<P>& m, const dynamics::Measurement<T>& y,
                                              const T* follower, const T* law, T* dlaw,
                                              const T* /*leader*/) {
    using L = dynamics::AdmittanceLaw;
    T e[3];
    for (int i = 0; i < 3; ++i) e[i] = L::DeadReckonedError(m, y, follower, law, dlaw, i);
    dynamics::AttitudeCommand<T> command = L::Commands(m.admittance, e, law, dlaw);
    dlaw[kIntegral] = e[2];
    command.collective += m.law_settings.values[0] * m.admittance.p_z * law[kIntegral];
    return command;
  }
};

}  // namespace tandemtune::test_parts
