#include "hedge/assignment.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hedge {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Above this magnitude, rewards are scaled down by a power of two before solving so that
// reduced costs and accumulated potentials (sums of up to ~2n entries) cannot overflow.
// Power-of-two scaling is exact, so it never changes which assignment is optimal.
constexpr int kSafeExponent = 900;
constexpr double kMaxSafeMagnitude = 0x1p900;  // 2^kSafeExponent.

// Scratch space for the solver. The planner calls us in a hot loop on tiny matrices, so the
// buffers are kept per thread and only ever grow.
struct Workspace {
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

// Shortest augmenting path Hungarian algorithm (e-maxx / Jonker-Volgenant formulation)
// minimising cost(i, j) = -scale * reward over an n x m problem with n <= m. When
// kTransposed, problem row i is reward column i, so rows > cols inputs need no copy.
// Fills column_of_row (sized to reward.rows(), pre-set to -1) in original orientation.
template <bool kTransposed>
void SolveShortestAugmentingPath(const Eigen::MatrixXd& reward, double scale, Workspace& ws,
                                 std::vector<int>& column_of_row) {
  const int n = static_cast<int>(kTransposed ? reward.cols() : reward.rows());
  const int m = static_cast<int>(kTransposed ? reward.rows() : reward.cols());
  // 1-based problem indices, as in the classic formulation where index 0 is the virtual
  // column that roots each augmenting path.
  auto cost = [&](int i, int j) -> double {
    return kTransposed ? -scale * reward(j - 1, i - 1) : -scale * reward(i - 1, j - 1);
  };

  ws.Reset(n, m);
  double* const u = ws.u.data();
  double* const v = ws.v.data();
  double* const minv = ws.minv.data();
  int* const p = ws.p.data();
  int* const way = ws.way.data();
  char* const used = ws.used.data();

  for (int i = 1; i <= n; ++i) {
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

}  // namespace hedge
