#include "hedge/assignment.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hedge {

// Scratch space for the solver. The planner calls us in a hot loop on tiny matrices, so the
// buffers are kept (per thread, or per RowSubsetAssignment) and only ever grow.
struct internal::AssignmentWorkspace {
  std::vector<double> u;     // Row potentials, 1-based; u[0] unused.
  std::vector<double> v;     // Column potentials; v[0] belongs to the virtual column 0.
  std::vector<double> minv;  // Shortest reduced distance to each column in this phase.
  std::vector<int> p;        // p[j] = row matched to column j (0 = free), 1-based.
  std::vector<int> way;      // Predecessor column on the shortest path tree.
  std::vector<char> used;    // Column already in the shortest path tree this phase.

  void Reset(int n, int m) {
    const std::size_t rows = static_cast<std::size_t>(n) + 1;
    const std::size_t cols = static_cast<std::size_t>(m) + 1;
    u.assign(rows, 0.0);
    v.assign(cols, 0.0);
    p.assign(cols, 0);
    way.assign(cols, 0);
    minv.resize(cols);
    used.resize(cols);
  }
};

namespace {

using Workspace = internal::AssignmentWorkspace;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Above this magnitude, rewards are scaled down by a power of two before solving so that
// reduced costs and accumulated potentials (sums of up to ~2n entries) cannot overflow.
// Power-of-two scaling is exact, so it never changes which assignment is optimal.
constexpr int kSafeExponent = 900;
constexpr double kMaxSafeMagnitude = 0x1p900;  // 2^kSafeExponent.

// Rejects non-finite entries (naming the first one in row-major order) and returns the
// largest absolute value, which decides whether the solver needs to rescale.
double ValidateAndMaxMagnitude(const Eigen::MatrixXd& reward) {
  double max_magnitude = 0.0;
  for (Eigen::Index r = 0; r < reward.rows(); ++r) {
    for (Eigen::Index c = 0; c < reward.cols(); ++c) {
      const double value = reward(r, c);
      if (!std::isfinite(value)) {
        std::ostringstream message;
        message << "MaxRewardAssignment: non-finite reward " << value << " at row " << r
                << ", column " << c;
        throw std::invalid_argument(message.str());
      }
      max_magnitude = std::max(max_magnitude, std::abs(value));
    }
  }
  return max_magnitude;
}

// One phase of the shortest augmenting path Hungarian algorithm (e-maxx / Jonker-Volgenant
// formulation) minimising cost(i, j): adds problem row i (1-based) to the optimal assignment of
// rows 1..i-1 that ws holds (potentials u and v, matching p; index 0 is the virtual column
// that roots each augmenting path). The state after row i depends only on rows 1..i, which
// RowSubsetAssignment relies on.
template <typename Cost>
void AddRow(int i, int m, const Cost& cost, Workspace& ws) {
  double* const u = ws.u.data();
  double* const v = ws.v.data();
  double* const minv = ws.minv.data();
  int* const p = ws.p.data();
  int* const way = ws.way.data();
  char* const used = ws.used.data();
  p[0] = i;
  int j0 = 0;
  std::fill(minv, minv + m + 1, kInf);
  std::fill(used, used + m + 1, char{0});
  // Dijkstra on reduced costs until we reach a free column.
  do {
    used[j0] = 1;
    const int i0 = p[j0];
    double delta = kInf;
    int j1 = 0;
    for (int j = 1; j <= m; ++j) {
      if (used[j]) continue;
      const double reduced = cost(i0, j) - u[i0] - v[j];
      if (reduced < minv[j]) {
        minv[j] = reduced;
        way[j] = j0;
      }
      // Strict '<' with j1 == 0 fallback keeps ties deterministic (lowest column wins)
      // and guarantees j1 names a real, unused column.
      if (j1 == 0 || minv[j] < delta) {
        delta = minv[j];
        j1 = j;
      }
    }
    for (int j = 0; j <= m; ++j) {
      if (used[j]) {
        u[p[j]] += delta;
        v[j] -= delta;
      } else {
        minv[j] -= delta;
      }
    }
    j0 = j1;
  } while (p[j0] != 0);
  // Flip the matching along the augmenting path back to the virtual root.
  do {
    const int j1 = way[j0];
    p[j0] = p[j1];
    j0 = j1;
  } while (j0 != 0);
}

// The Hungarian algorithm minimising cost(i, j) = -scale * reward over an n x m problem with
// n <= m. When kTransposed, problem row i is reward column i, so rows > cols inputs need no
// copy. Fills column_of_row (sized to reward.rows(), pre-set to -1) in original orientation.
template <bool kTransposed>
void SolveShortestAugmentingPath(const Eigen::MatrixXd& reward, double scale, Workspace& ws,
                                 std::vector<int>& column_of_row) {
  const int n = static_cast<int>(kTransposed ? reward.cols() : reward.rows());
  const int m = static_cast<int>(kTransposed ? reward.rows() : reward.cols());
  auto cost = [&](int i, int j) -> double {
    return kTransposed ? -scale * reward(j - 1, i - 1) : -scale * reward(i - 1, j - 1);
  };
  ws.Reset(n, m);
  for (int i = 1; i <= n; ++i) AddRow(i, m, cost, ws);
  const int* const p = ws.p.data();
  for (int j = 1; j <= m; ++j) {
    if (p[j] == 0) continue;
    if constexpr (kTransposed) {
      column_of_row[j - 1] = p[j] - 1;
    } else {
      column_of_row[p[j] - 1] = j - 1;
    }
  }
}

// Single row or single column: the best pair is just the first maximal entry.
void SolveSingleLine(const Eigen::MatrixXd& reward, std::vector<int>& column_of_row) {
  if (reward.rows() == 1) {
    Eigen::Index best = 0;
    for (Eigen::Index c = 1; c < reward.cols(); ++c) {
      if (reward(0, c) > reward(0, best)) best = c;
    }
    column_of_row[0] = static_cast<int>(best);
  } else {
    Eigen::Index best = 0;
    for (Eigen::Index r = 1; r < reward.rows(); ++r) {
      if (reward(r, 0) > reward(best, 0)) best = r;
    }
    column_of_row[best] = 0;
  }
}

}  // namespace

Assignment MaxRewardAssignment(const Eigen::MatrixXd& reward) {
  const double max_magnitude = ValidateAndMaxMagnitude(reward);

  Assignment result;
  const Eigen::Index rows = reward.rows();
  const Eigen::Index cols = reward.cols();
  result.column_of_row.assign(static_cast<std::size_t>(rows), -1);
  if (rows == 0 || cols == 0) return result;

  double scale = 1.0;
  if (max_magnitude > kMaxSafeMagnitude) {
    int exponent = 0;
    std::frexp(max_magnitude, &exponent);  // max_magnitude < 2^exponent.
    scale = std::ldexp(1.0, kSafeExponent - exponent);
  }

  if (rows == 1 || cols == 1) {
    SolveSingleLine(reward, result.column_of_row);
  } else if (rows == 2 && cols == 2) {
    // Only two perfect matchings; prefer the identity on ties. Scaled so the sums can't
    // overflow into a false tie.
    const bool identity =
        scale * reward(0, 0) + scale * reward(1, 1) >= scale * reward(0, 1) + scale * reward(1, 0);
    result.column_of_row[0] = identity ? 0 : 1;
    result.column_of_row[1] = identity ? 1 : 0;
  } else {
    thread_local Workspace workspace;
    if (rows <= cols) {
      SolveShortestAugmentingPath<false>(reward, scale, workspace, result.column_of_row);
    } else {
      SolveShortestAugmentingPath<true>(reward, scale, workspace, result.column_of_row);
    }
  }

  for (Eigen::Index r = 0; r < rows; ++r) {
    const int c = result.column_of_row[static_cast<std::size_t>(r)];
    if (c >= 0) result.total_reward += reward(r, c);
  }
  return result;
}

RowSubsetAssignment::RowSubsetAssignment()
    : workspace_(std::make_unique<internal::AssignmentWorkspace>()) {}
RowSubsetAssignment::~RowSubsetAssignment() = default;

void RowSubsetAssignment::Reset(const Eigen::MatrixXd& reward) {
  if (reward.rows() > 32) {
    throw std::invalid_argument("RowSubsetAssignment: more than 32 rows");
  }
  reward_ = reward;
  num_row_additions_ = 0;
  const int rows = static_cast<int>(reward.rows());
  // Non-finite rewards are left to MaxRewardAssignment's error, large ones to its rescaling.
  bool finite = true;
  double max_magnitude = 0.0;
  for (const double value : reward.reshaped()) {
    finite = finite && std::isfinite(value);
    max_magnitude = std::max(max_magnitude, std::abs(value));
  }
  keep_ = rows <= kMaxKeptRows && finite && max_magnitude <= kMaxSafeMagnitude;
  if (!keep_) return;
  stride_ = static_cast<int>(reward.cols()) + 1;
  const std::size_t states = std::size_t{1} << rows;
  if (stamp_.size() < states) stamp_.resize(states, 0);
  if (++generation_ == 0) {  // wrapped: no stamp may match by accident
    std::fill(stamp_.begin(), stamp_.end(), 0);
    generation_ = 1;
  }
  kept_u_.resize(states * (kMaxKeptRows + 1));
  kept_v_.resize(states * stride_);
  kept_p_.resize(states * stride_);
}

void RowSubsetAssignment::Load(std::uint32_t prefix, int num_rows) {
  Workspace& ws = *workspace_;
  if (ws.v.size() < static_cast<std::size_t>(stride_)) ws.Reset(kMaxKeptRows, stride_ - 1);
  if (ws.u.size() < static_cast<std::size_t>(kMaxKeptRows) + 1) ws.u.resize(kMaxKeptRows + 1);
  const auto at = static_cast<std::ptrdiff_t>(prefix);
  std::copy_n(kept_u_.begin() + at * (kMaxKeptRows + 1), num_rows + 1, ws.u.begin());
  std::copy_n(kept_v_.begin() + at * stride_, stride_, ws.v.begin());
  std::copy_n(kept_p_.begin() + at * stride_, stride_, ws.p.begin());
}

void RowSubsetAssignment::Keep(std::uint32_t prefix, int num_rows) {
  const Workspace& ws = *workspace_;
  const auto at = static_cast<std::ptrdiff_t>(prefix);
  std::copy_n(ws.u.begin(), num_rows + 1, kept_u_.begin() + at * (kMaxKeptRows + 1));
  std::copy_n(ws.v.begin(), stride_, kept_v_.begin() + at * stride_);
  std::copy_n(ws.p.begin(), stride_, kept_p_.begin() + at * stride_);
  stamp_[prefix] = generation_;
}

const Assignment& RowSubsetAssignment::Solve(std::uint32_t rows) {
  if (reward_.rows() < 32 && (rows >> reward_.rows()) != 0) {
    throw std::invalid_argument("RowSubsetAssignment::Solve: a row past the matrix's");
  }
  selected_.clear();
  for (std::uint32_t left = rows; left != 0; left &= left - 1) {
    selected_.push_back(std::countr_zero(left));
  }
  const int s = static_cast<int>(selected_.size());
  const int m = static_cast<int>(reward_.cols());
  // MaxRewardAssignment's special shapes (one line, two by two, more rows than columns) and
  // matrices whose states are not kept: solved on their own.
  if (!keep_ || s <= 1 || m <= 1 || (s == 2 && m == 2) || s > m) {
    submatrix_.resize(s, m);
    for (int t = 0; t < s; ++t) submatrix_.row(t) = reward_.row(selected_[t]);
    result_ = MaxRewardAssignment(submatrix_);
    return result_;
  }
  // The longest kept state of the subset's first rows, then the rest of its rows one by one
  // (each state kept for the subsets that start with it).
  std::uint32_t prefixes[33];  // not zeroed: this runs once per outcome
  prefixes[0] = 0;
  for (int t = 0; t < s; ++t) prefixes[t + 1] = prefixes[t] | (1u << selected_[t]);
  int q = s;
  while (q > 0 && stamp_[prefixes[q]] != generation_) --q;
  Workspace& ws = *workspace_;
  if (q == 0) {
    ws.Reset(s, m);
  } else {
    Load(prefixes[q], q);
    std::fill(ws.u.begin() + q + 1, ws.u.begin() + s + 1, 0.0);  // rows still to add
  }
  const double scale = 1.0;  // as MaxRewardAssignment's below kMaxSafeMagnitude
  const auto cost = [&](int i, int j) { return -scale * reward_(selected_[i - 1], j - 1); };
  for (int t = q + 1; t <= s; ++t) {
    AddRow(t, m, cost, ws);
    ++num_row_additions_;
    Keep(prefixes[t], t);
  }
  result_.column_of_row.assign(static_cast<std::size_t>(s), -1);
  for (int j = 1; j <= m; ++j) {
    if (ws.p[j] != 0) result_.column_of_row[ws.p[j] - 1] = j - 1;
  }
  result_.total_reward = 0.0;
  for (int t = 0; t < s; ++t)
    result_.total_reward += reward_(selected_[t], result_.column_of_row[t]);
  return result_;
}

}  // namespace hedge
