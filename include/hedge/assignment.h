// Rectangular linear sum assignment on real-valued rewards (docs/model.md "Final assignment").
#pragma once

#include <cstdint>
#include <memory>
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

namespace internal {
struct AssignmentWorkspace;
}

// MaxRewardAssignment of many row subsets of one reward matrix: the evaluator's case, where
// the outcomes below a decision node are the subsets of its survivors, all with the rewards
// from its waypoints. The solver adds rows one at a time, so the state after a subset's first
// rows is kept for every later subset that starts with the same rows: all 2^n subsets, asked
// for in any order, take 2^n - 1 row additions instead of n 2^(n-1). Each result is exactly
// MaxRewardAssignment of the subset's rows (the same rows in the same order, the same
// arithmetic), ties included.
class RowSubsetAssignment {
 public:
  // States are kept for up to this many rows (2^rows of them); with more, or with rewards so
  // large that the solver rescales them, each subset is solved on its own.
  static constexpr int kMaxKeptRows = 14;

  RowSubsetAssignment();
  ~RowSubsetAssignment();
  RowSubsetAssignment(const RowSubsetAssignment&) = delete;
  RowSubsetAssignment& operator=(const RowSubsetAssignment&) = delete;

  // Copies `reward` (at most 32 rows) and forgets the previous matrix's states; the storage is
  // kept for the next one.
  void Reset(const Eigen::MatrixXd& reward);
  // MaxRewardAssignment of the submatrix of the rows in `rows` (bit r: row r, ascending): its
  // column_of_row lists those rows in order. Valid until the next call.
  const Assignment& Solve(std::uint32_t rows);
  // The solver's row additions since the last Reset: what the kept states save.
  std::int64_t num_row_additions() const { return num_row_additions_; }

 private:
  void Load(std::uint32_t prefix, int num_rows);
  void Keep(std::uint32_t prefix, int num_rows);

  Eigen::MatrixXd reward_;
  bool keep_ = false;
  int stride_ = 0;  // m + 1: one state's v and p
  // stamp_[prefix] == generation_: the state after the rows in `prefix` is kept.
  std::vector<std::uint32_t> stamp_;
  std::uint32_t generation_ = 0;
  std::int64_t num_row_additions_ = 0;
  std::vector<double> kept_u_, kept_v_;
  std::vector<int> kept_p_;
  std::vector<int> selected_;
  Eigen::MatrixXd submatrix_;
  Assignment result_;
  std::unique_ptr<internal::AssignmentWorkspace> workspace_;
};

}  // namespace hedge
