// The article's published numbers (Sensors 2022, 22(8), 2923), as in data/*.csv (a test checks that
// they agree), so that `tandemtune run` can put them beside its own without finding files.
#pragma once

namespace tandemtune::article {

struct Table1Row {
  double pz_rpm_per_N;
  double err_cm;
};
/// Table 1: peak Err_z against P_Z at mP = 5 kg.
inline constexpr Table1Row kTable1[] = {
    {40, 22.4},  {45, 19.4},  {50, 16.2},  {55, 13.8},  {60, 11.8},  {65, 10.0},  {70, 8.5},
    {75, 7.1},   {80, 6.0},   {85, 5.0},   {90, 4.2},   {95, 4.8},   {100, 5.5},  {105, 6.2},
    {110, 7.1},  {115, 8.0},  {120, 8.7},  {125, 9.75}, {130, 10.6}, {135, 11.4}, {140, 12.2},
    {145, 13.0}, {150, 13.7}, {155, 14.4}, {160, 15.1}, {165, 15.7}, {170, 16.3}, {175, 16.9},
    {180, 17.5}, {185, 18.0}, {190, 18.6}, {195, 19.1}, {200, 19.8}, {205, 20.4}, {210, 21.0},
};

struct Table2Row {
  double mass_kg;
  double pz_opt_rpm_per_N;
};
/// Table 2: the optimal gain per payload mass.
inline constexpr Table2Row kTable2[] = {
    {0.00, 210}, {0.25, 195}, {0.50, 185}, {0.75, 177}, {1.00, 170}, {1.25, 160}, {1.50, 155},
    {1.75, 150}, {2.00, 145}, {2.25, 140}, {2.50, 135}, {2.75, 132}, {3.00, 128}, {3.25, 125},
    {3.50, 120}, {3.75, 117}, {4.00, 113}, {4.25, 110}, {4.50, 105}, {4.75, 98},  {5.00, 95},
};

struct Table3Row {
  double mass_kg;
  double pz_fixed_rpm_per_N;
  double err_fixed_cm;
  double pz_opt_rpm_per_N;
  double err_min_cm;
};
/// Table 3: the error at the fixed gain against the error at P_Z,opt.
inline constexpr Table3Row kTable3[] = {
    {5.00, 200, 19.5, 95, 4.2},
    {4.50, 200, 13.7, 98, 2.2},
    {4.00, 200, 11.2, 113, 1.4},
};

}  // namespace tandemtune::article
