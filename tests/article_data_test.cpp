// The article's numbers that `tandemtune run` embeds are those of data/*.csv.
#include "article_data.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::vector<std::vector<double>> ReadCsv(const std::string& name) {
  std::ifstream in(std::filesystem::path(TANDEMTUNE_SOURCE_DIR) / "data" / name);
  std::vector<std::vector<double>> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

TEST(ArticleData, EmbeddedTablesEqualTheDataFiles) {
  using namespace tandemtune::article;
  const auto t1 = ReadCsv("table1_err_vs_pz_mp5.csv");
  ASSERT_EQ(t1.size(), std::size(kTable1));
  for (std::size_t i = 0; i < t1.size(); ++i) {
    EXPECT_EQ(t1[i][0], kTable1[i].pz_rpm_per_N);
    EXPECT_EQ(t1[i][1], kTable1[i].err_cm);
  }
  const auto t2 = ReadCsv("table2_adaptation.csv");
  ASSERT_EQ(t2.size(), std::size(kTable2));
  for (std::size_t i = 0; i < t2.size(); ++i) {
    EXPECT_EQ(t2[i][0], kTable2[i].mass_kg);
    EXPECT_EQ(t2[i][1], kTable2[i].pz_opt_rpm_per_N);
  }
  const auto t3 = ReadCsv("table3_adaptation_effect.csv");
  ASSERT_EQ(t3.size(), std::size(kTable3));
  for (std::size_t i = 0; i < t3.size(); ++i) {
    EXPECT_EQ(t3[i][0], kTable3[i].mass_kg);
    EXPECT_EQ(t3[i][2], kTable3[i].err_fixed_cm);
    EXPECT_EQ(t3[i][4], kTable3[i].err_min_cm);
  }
}

}  // namespace
