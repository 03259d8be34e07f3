#include "hedge/assignment.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include <doctest/doctest.h>

#include "test_support.h"

namespace {

using hedge::test::BruteForceBest;

// Checks shape, distinct in-range columns and cardinality min(rows, cols); returns the sum of
// the chosen entries.
double CheckValidAndSum(const Eigen::MatrixXd& reward, const hedge::Assignment& a) {
  REQUIRE(a.column_of_row.size() == static_cast<std::size_t>(reward.rows()));
  std::vector<bool> column_used(static_cast<std::size_t>(reward.cols()), false);
  Eigen::Index assigned = 0;
  double sum = 0.0;
  for (Eigen::Index r = 0; r < reward.rows(); ++r) {
    const int c = a.column_of_row[static_cast<std::size_t>(r)];
    if (c == -1) {
      // Rows go unassigned only when there are more rows than columns.
      CHECK(reward.rows() > reward.cols());
      continue;
    }
    REQUIRE(c >= 0);
    REQUIRE(c < reward.cols());
    CHECK_FALSE(column_used[static_cast<std::size_t>(c)]);
    column_used[static_cast<std::size_t>(c)] = true;
    ++assigned;
    sum += reward(r, c);
  }
  CHECK(assigned == std::min(reward.rows(), reward.cols()));
  return sum;
}

enum class Fill { kUniform, kSmallIntegers, kNegative, kConstant, kWideRange };

Eigen::MatrixXd RandomMatrix(int rows, int cols, Fill fill, std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(-10.0, 10.0);
  std::uniform_int_distribution<int> small(-2, 2);
  std::uniform_real_distribution<double> negative(-100.0, -0.5);
  std::uniform_real_distribution<double> exponent(-6.0, 6.0);
  const double constant = uniform(rng);
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      switch (fill) {
        case Fill::kUniform:
          m(r, c) = uniform(rng);
          break;
        case Fill::kSmallIntegers:
          m(r, c) = small(rng);
          break;  // Many ties.
        case Fill::kNegative:
          m(r, c) = negative(rng);
          break;
        case Fill::kConstant:
          m(r, c) = constant;
          break;
        case Fill::kWideRange:
          m(r, c) = (small(rng) >= 0 ? 1.0 : -1.0) * std::pow(10.0, exponent(rng));
          break;
      }
    }
  }
  return m;
}

}  // namespace

TEST_CASE("MaxRewardAssignment matches brute force on every shape up to 6x6") {
  std::mt19937 rng(20240611u);
  const Fill fills[] = {Fill::kUniform, Fill::kSmallIntegers, Fill::kNegative, Fill::kConstant,
                        Fill::kWideRange};
  for (int rows = 1; rows <= 6; ++rows) {
    for (int cols = 1; cols <= 6; ++cols) {
      for (Fill fill : fills) {
        const int trials = fill == Fill::kConstant ? 3 : 60;
        for (int trial = 0; trial < trials; ++trial) {
          const Eigen::MatrixXd reward = RandomMatrix(rows, cols, fill, rng);
          CAPTURE(rows);
          CAPTURE(cols);
          CAPTURE(static_cast<int>(fill));
          CAPTURE(trial);
          const hedge::Assignment a = hedge::MaxRewardAssignment(reward);
          const double sum = CheckValidAndSum(reward, a);
          const double best = BruteForceBest(reward).total;
          const double tolerance = 1e-9 * std::max(1.0, reward.cwiseAbs().maxCoeff());
          CHECK(std::abs(a.total_reward - sum) <= tolerance);
          CHECK(std::abs(a.total_reward - best) <= tolerance);
        }
      }
    }
  }
}

TEST_CASE("MaxRewardAssignment is deterministic") {
  std::mt19937 rng(7u);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::MatrixXd reward = RandomMatrix(4, 5, Fill::kSmallIntegers, rng);
    const hedge::Assignment first = hedge::MaxRewardAssignment(reward);
    const hedge::Assignment second = hedge::MaxRewardAssignment(reward);
    CHECK(first.column_of_row == second.column_of_row);
    CHECK(first.total_reward == second.total_reward);
    const hedge::Assignment transposed_first = hedge::MaxRewardAssignment(reward.transpose());
    const hedge::Assignment transposed_second = hedge::MaxRewardAssignment(reward.transpose());
    CHECK(transposed_first.column_of_row == transposed_second.column_of_row);
  }
}

TEST_CASE("MaxRewardAssignment hand examples") {
  SUBCASE("square 3x3 with a unique optimum") {
    Eigen::MatrixXd reward(3, 3);
    reward << 4, 1, 3, 2, 0, 5, 3, 2, 2;
    const hedge::Assignment a = hedge::MaxRewardAssignment(reward);
    CHECK(a.column_of_row == std::vector<int>{0, 2, 1});
    CHECK(a.total_reward == doctest::Approx(11.0));
  }
  SUBCASE("wide 2x3 leaves one column free") {
    Eigen::MatrixXd reward(2, 3);
    reward << 1, 5, 3, 4, 7, 2;
    const hedge::Assignment a = hedge::MaxRewardAssignment(reward);
    CHECK(a.column_of_row == std::vector<int>{2, 1});
    CHECK(a.total_reward == doctest::Approx(10.0));
  }
  SUBCASE("tall 3x2 with all-negative rewards still fills every column") {
    Eigen::MatrixXd reward(3, 2);
    reward << -1, -2, -3, -5, -10, -10;
    const hedge::Assignment a = hedge::MaxRewardAssignment(reward);
    CHECK(a.column_of_row == std::vector<int>{1, 0, -1});
    CHECK(a.total_reward == doctest::Approx(-5.0));
  }
  SUBCASE("2x2 picks the anti-diagonal when it is better") {
    Eigen::MatrixXd reward(2, 2);
    reward << 1, 3, 4, 1;
    const hedge::Assignment a = hedge::MaxRewardAssignment(reward);
    CHECK(a.column_of_row == std::vector<int>{1, 0});
    CHECK(a.total_reward == doctest::Approx(7.0));
  }
  SUBCASE("single row and single column take the argmax") {
    Eigen::MatrixXd row(1, 4);
    row << -3, 2, -1, 0.5;
    const hedge::Assignment a = hedge::MaxRewardAssignment(row);
    CHECK(a.column_of_row == std::vector<int>{1});
    CHECK(a.total_reward == doctest::Approx(2.0));

    const hedge::Assignment b = hedge::MaxRewardAssignment(row.transpose());
    CHECK(b.column_of_row == std::vector<int>{-1, 0, -1, -1});
    CHECK(b.total_reward == doctest::Approx(2.0));
  }
}

TEST_CASE("MaxRewardAssignment survives rewards near the double range") {
  // Without rescaling, reduced costs such as 1e308 - (-1e308) would overflow to infinity.
  std::mt19937 rng(99u);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const int shapes[][2] = {{3, 3}, {3, 4}, {4, 3}, {4, 4}, {4, 5}, {5, 4}, {5, 5}, {2, 2}};
  for (const auto& shape : shapes) {
    for (int trial = 0; trial < 100; ++trial) {
      Eigen::MatrixXd reward(shape[0], shape[1]);
      for (Eigen::Index r = 0; r < reward.rows(); ++r) {
        for (Eigen::Index c = 0; c < reward.cols(); ++c) reward(r, c) = 1.7e308 * uniform(rng);
      }
      CAPTURE(shape[0]);
      CAPTURE(shape[1]);
      CAPTURE(trial);
      const hedge::Assignment a = hedge::MaxRewardAssignment(reward);
      CheckValidAndSum(reward, a);
      // Compare on an exactly down-scaled copy, where sums cannot overflow.
      const Eigen::MatrixXd scaled = reward * 0x1p-20;
      double chosen = 0.0;
      for (Eigen::Index r = 0; r < reward.rows(); ++r) {
        const int c = a.column_of_row[static_cast<std::size_t>(r)];
        if (c >= 0) chosen += scaled(r, c);
      }
      const double best = BruteForceBest(scaled).total;
      CHECK(std::abs(chosen - best) <= 1e-9 * scaled.cwiseAbs().maxCoeff());
    }
  }
}

TEST_CASE("MaxRewardAssignment on empty matrices") {
  const hedge::Assignment none = hedge::MaxRewardAssignment(Eigen::MatrixXd(0, 0));
  CHECK(none.column_of_row.empty());
  CHECK(none.total_reward == 0.0);

  const hedge::Assignment no_rows = hedge::MaxRewardAssignment(Eigen::MatrixXd(0, 3));
  CHECK(no_rows.column_of_row.empty());
  CHECK(no_rows.total_reward == 0.0);

  const hedge::Assignment no_cols = hedge::MaxRewardAssignment(Eigen::MatrixXd(3, 0));
  CHECK(no_cols.column_of_row == std::vector<int>{-1, -1, -1});
  CHECK(no_cols.total_reward == 0.0);
}

TEST_CASE("MaxRewardAssignment rejects non-finite rewards, naming the entry") {
  Eigen::MatrixXd reward = Eigen::MatrixXd::Ones(3, 4);
  reward(1, 2) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH_AS(hedge::MaxRewardAssignment(reward), doctest::Contains("row 1, column 2"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::MaxRewardAssignment(reward), doctest::Contains("nan"),
                       std::invalid_argument);

  Eigen::MatrixXd tiny = Eigen::MatrixXd::Zero(1, 1);
  tiny(0, 0) = -std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH_AS(hedge::MaxRewardAssignment(tiny), doctest::Contains("row 0, column 0"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::MaxRewardAssignment(tiny), doctest::Contains("inf"),
                       std::invalid_argument);
}

namespace {

// MaxRewardAssignment of the rows of `reward` in `rows` (bit r: row r), the reference.
hedge::Assignment SubsetReference(const Eigen::MatrixXd& reward, std::uint32_t rows) {
  std::vector<Eigen::Index> selected;
  for (Eigen::Index r = 0; r < reward.rows(); ++r) {
    if ((rows >> r) & 1u) selected.push_back(r);
  }
  Eigen::MatrixXd sub(static_cast<Eigen::Index>(selected.size()), reward.cols());
  for (std::size_t t = 0; t < selected.size(); ++t) {
    sub.row(static_cast<Eigen::Index>(t)) = reward.row(selected[t]);
  }
  return hedge::MaxRewardAssignment(sub);
}

// Every subset of the rows, in `order`, on one object: each result must be the reference's
// bit for bit (the same columns on ties, the same total).
void CheckEverySubset(hedge::RowSubsetAssignment& subsets, const Eigen::MatrixXd& reward,
                      const std::vector<std::uint32_t>& order) {
  subsets.Reset(reward);
  for (const std::uint32_t rows : order) {
    CAPTURE(rows);
    const hedge::Assignment expected = SubsetReference(reward, rows);
    const hedge::Assignment& got = subsets.Solve(rows);
    CHECK(got.column_of_row == expected.column_of_row);
    CHECK(got.total_reward == expected.total_reward);
  }
}

}  // namespace

TEST_CASE("RowSubsetAssignment is MaxRewardAssignment of every row subset, ties included") {
  std::mt19937 rng(20261221u);
  hedge::RowSubsetAssignment subsets;  // one object throughout: stale states must not leak
  const Fill fills[] = {Fill::kUniform, Fill::kSmallIntegers, Fill::kNegative, Fill::kConstant,
                        Fill::kWideRange};
  for (int rows = 0; rows <= 7; ++rows) {
    for (int cols = 0; cols <= 8; ++cols) {
      for (const Fill fill : fills) {
        CAPTURE(rows);
        CAPTURE(cols);
        CAPTURE(static_cast<int>(fill));
        const Eigen::MatrixXd reward = RandomMatrix(rows, cols, fill, rng);
        std::vector<std::uint32_t> order(std::size_t{1} << rows);
        for (std::size_t s = 0; s < order.size(); ++s) order[s] = static_cast<std::uint32_t>(s);
        CheckEverySubset(subsets, reward, order);
        std::reverse(order.begin(), order.end());
        CheckEverySubset(subsets, reward, order);
        std::shuffle(order.begin(), order.end(), rng);
        CheckEverySubset(subsets, reward, order);
      }
    }
  }
}

TEST_CASE("RowSubsetAssignment adds each kept state's row once") {
  // n x n, n >= 3: the subsets of two or more rows are solved from kept states; the states
  // needed are theirs and their first rows' (every single row but the last), 2^n - 2 in all,
  // each one row addition. Solving each subset on its own takes n 2^(n-1) - n of them.
  std::mt19937 rng(5u);
  hedge::RowSubsetAssignment subsets;
  for (int n = 3; n <= 10; ++n) {
    CAPTURE(n);
    subsets.Reset(RandomMatrix(n, n, Fill::kUniform, rng));
    std::vector<std::uint32_t> order(std::size_t{1} << n);
    for (std::size_t s = 0; s < order.size(); ++s) order[s] = static_cast<std::uint32_t>(s);
    std::shuffle(order.begin(), order.end(), rng);
    for (const std::uint32_t rows : order) subsets.Solve(rows);
    CHECK(subsets.num_row_additions() == (std::int64_t{1} << n) - 2);
    for (const std::uint32_t rows : order) subsets.Solve(rows);  // all kept: nothing added
    CHECK(subsets.num_row_additions() == (std::int64_t{1} << n) - 2);
  }
}

TEST_CASE("RowSubsetAssignment past its kept rows, at huge rewards and with non-finite ones") {
  std::mt19937 rng(11u);
  hedge::RowSubsetAssignment subsets;
  SUBCASE("more rows than it keeps states for") {
    const int n = hedge::RowSubsetAssignment::kMaxKeptRows + 2;
    const Eigen::MatrixXd reward = RandomMatrix(n, n + 1, Fill::kSmallIntegers, rng);
    std::uniform_int_distribution<std::uint32_t> mask(0, (1u << n) - 1);
    std::vector<std::uint32_t> order(200);
    for (std::uint32_t& rows : order) rows = mask(rng);
    CheckEverySubset(subsets, reward, order);
    CHECK(subsets.num_row_additions() == 0);
  }
  SUBCASE("rewards the solver rescales") {
    Eigen::MatrixXd reward = RandomMatrix(5, 6, Fill::kUniform, rng) * 1.7e307;
    std::vector<std::uint32_t> order(32);
    for (std::size_t s = 0; s < order.size(); ++s) order[s] = static_cast<std::uint32_t>(s);
    CheckEverySubset(subsets, reward, order);
  }
  SUBCASE("a NaN is named for the subsets that hold it, and only for them") {
    Eigen::MatrixXd reward = RandomMatrix(4, 4, Fill::kUniform, rng);
    reward(2, 1) = std::numeric_limits<double>::quiet_NaN();
    subsets.Reset(reward);
    CHECK_THROWS_WITH_AS(subsets.Solve(0b0111), doctest::Contains("row 2, column 1"),
                         std::invalid_argument);
    const hedge::Assignment expected = SubsetReference(reward, 0b1011);
    CHECK(subsets.Solve(0b1011).column_of_row == expected.column_of_row);
  }
  SUBCASE("more than 32 rows, or a row past the matrix's") {
    CHECK_THROWS_AS(subsets.Reset(Eigen::MatrixXd::Zero(33, 2)), std::invalid_argument);
    subsets.Reset(Eigen::MatrixXd::Zero(3, 3));
    CHECK_THROWS_AS(subsets.Solve(0b1001), std::invalid_argument);
  }
}
