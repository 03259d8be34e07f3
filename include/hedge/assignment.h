// Rectangular linear sum assignment on real-valued rewards (docs/model.md "Final assignment").
#pragma once

#include <vector>

#include <Eigen/Core>

namespace hedge {

struct Assignment {
  // column_of_row[r] is the column assigned to row r, or -1 when row r gets none.
  std::vector<int> column_of_row;
  double total_reward = 0.0;
};

// Pairs min(rows, cols) rows with distinct columns so that the sum of reward(r, c) over the
// pairs is as large as possible (every row is assigned when rows <= cols, every column when
// cols <= rows). O(n^2 m) shortest augmenting paths (Jonker-Volgenant style) on doubles.
// Entries must be finite; throws std::invalid_argument otherwise.
Assignment MaxRewardAssignment(const Eigen::MatrixXd& reward);

}  // namespace hedge
