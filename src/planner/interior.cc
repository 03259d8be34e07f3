#include "planner/interior.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace hedge::internal {
namespace {

using Eigen::Matrix2d;
using Eigen::Vector2d;

// One smooth convex inequality g(y) <= 0: its slack s = -g, multiplier lambda, the gradient of g
// in its waypoint's position and, within an iteration, the step's ds and dlambda.
struct Constraint {
  double s = 0.0;
  double lambda = 0.0;
  Vector2d gz = Vector2d::Zero();
  double ds = 0.0;
  double dlambda = 0.0;
  double correction = 0.0;  // Mehrotra's ds dlambda of the predictor step
};

// The problem over the waypoints that carry weight (see SolveTermsInterior), in the positions x
// and one epigraph variable t_j >= |x_v - d_j| per term, minimising sum w_j t_j:
//   term j:    |x_v - d_j|^2 / t_j - t_j <= 0     (convex for t_j > 0, smooth at x_v = d_j)
//   reach v:   (|x_v - x_parent|^2 - r_v^2) / 2 r_v <= 0
//   finish f:  (|x_v - e_f|^2 - R_f^2) / 2 R_f <= 0
// Each primal-dual Newton system H dy = -(c + sigma mu sum grad g / s), with
// H = sum lambda hess g + sum (lambda / s) grad g grad g^T, has t_j only in its own term, and
// the reaches couple a waypoint only with its parent: after the t_j are eliminated it is a
// tree of 2 x 2 blocks, factored from the leaves up in O(waypoints + terms).
class InteriorSolve {
 public:
  InteriorSolve(const FreeWaypoints& free, const std::vector<Term>& terms)
      : free_(free),
        terms_(terms),
        N_(static_cast<int>(free.index.size())),
        T_(static_cast<int>(terms.size())),
        F_(static_cast<int>(free.finish_reach.size())),
        x_(N_),
        x_try_(N_),
        dx_(N_),
        rhs_(N_),
        block_(N_),
        inverse_(N_),
        coupling_(N_),
        t_(T_),
        t_try_(T_),
        dt_(T_),
        gt_(T_),
        htt_(T_),
        rt_(T_),
        hvt_(T_),
        term_(T_),
        reach_(N_),
        finish_(F_),
        term_try_(T_),
        reach_try_(N_),
        finish_try_(F_) {}

  // From `start`, pulled strictly inside every disc; false if no such start was found.
  bool Start(const std::vector<Vector2d>& start) {
    // Every offset pulled in by the same factor, halfway if the finish reaches allow it,
    // else less: a waypoint moves every waypoint below it, so the factor is the whole tree's.
    bool placed = false;
    for (const double pull : {0.5, 0.9, 0.99, 0.999}) {
      for (int v = 0; v < N_; ++v) {
        const Vector2d z =
            start[v] - (free_.parent[v] < 0 ? free_.origin[v] : start[free_.parent[v]]);
        const double norm = z.norm();
        x_[v] =
            Base(x_, v) + (norm > pull * free_.radius[v] ? z * (pull * free_.radius[v] / norm) : z);
      }
      placed = true;
      for (int f = 0; f < F_ && placed; ++f) placed = FinishG(x_, f) < 0.0;
      if (placed) break;
    }
    if (!placed) return false;
    // t_j a little above its distance; lambda_j makes t_j's own equation hold (w_j = lambda_j
    // (1 + |z|^2 / t_j^2)); the discs' multipliers start at the terms' mean s lambda.
    double mean = 0.0;
    for (int j = 0; j < T_; ++j) {
      const double distance = (x_[terms_[j].var] - terms_[j].destination).norm();
      t_[j] = 1.1 * distance + 0.1 * free_.radius[terms_[j].var] + 1e-12;
      term_[j].s = -TermG(x_, t_, j);
      term_[j].lambda = terms_[j].weight / (1.0 + distance * distance / (t_[j] * t_[j]));
      mean += term_[j].s * term_[j].lambda;
    }
    mean = T_ > 0 ? mean / T_ : 1.0;
    for (int v = 0; v < N_; ++v) {
      reach_[v].s = -ReachG(x_, v);
      reach_[v].lambda = mean / reach_[v].s;
    }
    for (int f = 0; f < F_; ++f) {
      finish_[f].s = -FinishG(x_, f);
      finish_[f].lambda = mean / finish_[f].s;
    }
    return true;
  }

  // Until the duality gap is below tolerance times the terms' size; the iterations taken.
  int Run(int max_iterations, double tolerance, const StopCondition& stop, bool* converged,
          double* relative_gap) {
    // The gap is measured against the terms' size (sum of |constant| + weight x reach: the
    // scale of their value), not the distance sum, which is 0 when every waypoint can sit on
    // its destination.
    double size = 0.0;
    for (const Term& term : terms_)
      size += std::abs(term.constant) + term.weight * free_.radius[term.var];
    const int M = T_ + N_ + F_;
    // Mehrotra's sigma, but more centring after a step cut short by the curved constraints.
    double sigma_floor = 1e-6;
    *converged = false;
    int iterations = 0;
    if (!(size > 0.0)) {
      // No term (only finish reaches): any feasible point is optimal, and the start is one.
      *converged = true;
      *relative_gap = 0.0;
      return 0;
    }
    for (;; ++iterations) {
      const double mu = Gap() / M;
      *relative_gap = mu * M / size;
      if (mu * M <= tolerance * size) {
        *converged = true;
        break;
      }
      if (iterations == max_iterations) break;
      if (stop.ShouldStop()) break;
      Factor();
      Direction(0.0, false);
      double primal, dual;
      const double mu_affine = StepLimits(&primal, &dual) / M;
      const double sigma = std::clamp(std::pow(mu_affine / mu, 3.0), sigma_floor, 1.0);
      Direction(sigma * mu, true);
      StepLimits(&primal, &dual);
      const double alpha = Step(0.99 * std::min({1.0, primal, dual}), M);
      if (alpha == 0.0) break;
      sigma_floor = alpha < 0.25 ? std::min(0.5, std::max(10.0 * sigma_floor, 0.1)) : 1e-6;
    }
    return iterations;
  }

  const std::vector<Vector2d>& x() const { return x_; }

 private:
  Vector2d Base(const std::vector<Vector2d>& at, int v) const {
    return free_.parent[v] < 0 ? free_.origin[v] : at[free_.parent[v]];
  }
  double TermG(const std::vector<Vector2d>& at, const std::vector<double>& t, int j) const {
    return (at[terms_[j].var] - terms_[j].destination).squaredNorm() / t[j] - t[j];
  }
  double ReachG(const std::vector<Vector2d>& at, int v) const {
    const double r = free_.radius[v];
    return ((at[v] - Base(at, v)).squaredNorm() - r * r) / (2.0 * r);
  }
  double FinishG(const std::vector<Vector2d>& at, int f) const {
    const FreeWaypoints::FinishReach& reach = free_.finish_reach[f];
    return ((at[reach.var] - reach.destination).squaredNorm() - reach.radius * reach.radius) /
           (2.0 * reach.radius);
  }
  double Gap() const {
    double gap = 0.0;
    for (const Constraint& c : term_) gap += c.s * c.lambda;
    for (const Constraint& c : reach_) gap += c.s * c.lambda;
    for (const Constraint& c : finish_) gap += c.s * c.lambda;
    return gap;
  }

  // H, with each t_j eliminated into its waypoint's block, factored from the leaves up.
  void Factor() {
    for (int v = 0; v < N_; ++v) block_[v].setZero();
    for (int j = 0; j < T_; ++j) {
      const int v = terms_[j].var;
      const Vector2d z = x_[v] - terms_[j].destination;
      const double t = t_[j], l = term_[j].lambda, ratio = l / term_[j].s;
      term_[j].gz = 2.0 * z / t;
      gt_[j] = -z.squaredNorm() / (t * t) - 1.0;
      hvt_[j] = (-2.0 * l / (t * t)) * z + (ratio * gt_[j]) * term_[j].gz;
      htt_[j] = 2.0 * l * z.squaredNorm() / (t * t * t) + ratio * gt_[j] * gt_[j];
      block_[v] += (2.0 * l / t) * Matrix2d::Identity() +
                   ratio * term_[j].gz * term_[j].gz.transpose() -
                   hvt_[j] * hvt_[j].transpose() / htt_[j];
    }
    for (int v = 0; v < N_; ++v) {
      const double r = free_.radius[v];
      Constraint& c = reach_[v];
      c.gz = (x_[v] - Base(x_, v)) / r;
      coupling_[v] =
          (c.lambda / r) * Matrix2d::Identity() + (c.lambda / c.s) * c.gz * c.gz.transpose();
      block_[v] += coupling_[v];
      if (free_.parent[v] >= 0) block_[free_.parent[v]] += coupling_[v];
    }
    for (int f = 0; f < F_; ++f) {
      const FreeWaypoints::FinishReach& reach = free_.finish_reach[f];
      Constraint& c = finish_[f];
      c.gz = (x_[reach.var] - reach.destination) / reach.radius;
      block_[reach.var] += (c.lambda / reach.radius) * Matrix2d::Identity() +
                           (c.lambda / c.s) * c.gz * c.gz.transpose();
    }
    // The coupling between v and its parent is -coupling_[v] (symmetric).
    for (int v = N_ - 1; v >= 0; --v) {
      inverse_[v] = block_[v].inverse();
      if (free_.parent[v] >= 0) {
        block_[free_.parent[v]] -= coupling_[v] * inverse_[v] * coupling_[v];
      }
    }
  }

  // The step for centring target sm = sigma mu: dx, dt, and each constraint's ds and dlambda.
  // With `correct`, each constraint's target is less the predictor's ds dlambda (Mehrotra's
  // corrector), which the predictor's call leaves in `correction`.
  void Direction(double sm, bool correct) {
    auto target = [&](const Constraint& c) { return correct ? sm - c.correction : sm; };
    for (int v = 0; v < N_; ++v) rhs_[v].setZero();
    for (int j = 0; j < T_; ++j) {
      const double k = target(term_[j]) / term_[j].s;
      rt_[j] = -(terms_[j].weight + k * gt_[j]);
      rhs_[terms_[j].var] -= k * term_[j].gz + hvt_[j] * (rt_[j] / htt_[j]);
    }
    for (int v = 0; v < N_; ++v) {
      const Vector2d g = (target(reach_[v]) / reach_[v].s) * reach_[v].gz;
      rhs_[v] -= g;
      if (free_.parent[v] >= 0) rhs_[free_.parent[v]] += g;
    }
    for (int f = 0; f < F_; ++f) {
      rhs_[free_.finish_reach[f].var] -= (target(finish_[f]) / finish_[f].s) * finish_[f].gz;
    }
    for (int v = N_ - 1; v >= 0; --v) {
      if (free_.parent[v] >= 0) rhs_[free_.parent[v]] += coupling_[v] * (inverse_[v] * rhs_[v]);
    }
    for (int v = 0; v < N_; ++v) {
      Vector2d r = rhs_[v];
      if (free_.parent[v] >= 0) r += coupling_[v] * dx_[free_.parent[v]];
      dx_[v] = inverse_[v] * r;
    }
    // ds = -grad g . dy, and lambda ds + s dlambda = sm - lambda s.
    auto multiplier = [&](Constraint& c) {
      c.dlambda = (target(c) - c.lambda * c.s - c.lambda * c.ds) / c.s;
      if (!correct) c.correction = c.ds * c.dlambda;
    };
    for (int j = 0; j < T_; ++j) {
      const int v = terms_[j].var;
      dt_[j] = (rt_[j] - hvt_[j].dot(dx_[v])) / htt_[j];
      term_[j].ds = -(term_[j].gz.dot(dx_[v]) + gt_[j] * dt_[j]);
      multiplier(term_[j]);
    }
    for (int v = 0; v < N_; ++v) {
      const Vector2d d = free_.parent[v] >= 0 ? Vector2d(dx_[v] - dx_[free_.parent[v]]) : dx_[v];
      reach_[v].ds = -reach_[v].gz.dot(d);
      multiplier(reach_[v]);
    }
    for (int f = 0; f < F_; ++f) {
      finish_[f].ds = -finish_[f].gz.dot(dx_[free_.finish_reach[f].var]);
      multiplier(finish_[f]);
    }
  }

  // The longest primal and dual steps that keep the linearised slacks and the multipliers
  // nonnegative; returns the linearised gap after them.
  double StepLimits(double* primal, double* dual) const {
    double p = 1.0, d = 1.0;
    auto limit = [&](const Constraint& c) {
      if (c.ds < 0.0) p = std::min(p, -c.s / c.ds);
      if (c.dlambda < 0.0) d = std::min(d, -c.lambda / c.dlambda);
    };
    for (const Constraint& c : term_) limit(c);
    for (const Constraint& c : reach_) limit(c);
    for (const Constraint& c : finish_) limit(c);
    double gap = 0.0;
    auto add = [&](const Constraint& c) { gap += (c.s + p * c.ds) * (c.lambda + d * c.dlambda); };
    for (const Constraint& c : term_) add(c);
    for (const Constraint& c : reach_) add(c);
    for (const Constraint& c : finish_) add(c);
    *primal = p;
    *dual = d;
    return gap;
  }

  // One step of length alpha for both, halved until every actual slack is positive (the
  // constraints are curved) and no pair s lambda falls far below the mean; returns the step
  // taken, or 0 if none was found.
  double Step(double alpha, int M) {
    // No pair s lambda below a fraction of the mean (or, from a start less central than
    // that, half of where it is).
    double low_now = INFINITY;
    for (const Constraint& c : term_) low_now = std::min(low_now, c.s * c.lambda);
    for (const Constraint& c : reach_) low_now = std::min(low_now, c.s * c.lambda);
    for (const Constraint& c : finish_) low_now = std::min(low_now, c.s * c.lambda);
    const double neighbourhood = std::min(1e-3, 0.5 * low_now / (Gap() / M));
    for (int tries = 0; tries < 60; ++tries, alpha *= 0.5) {
      for (int v = 0; v < N_; ++v) x_try_[v] = x_[v] + alpha * dx_[v];
      for (int j = 0; j < T_; ++j) t_try_[j] = t_[j] + alpha * dt_[j];
      bool feasible = true;
      double sum = 0.0, low = INFINITY;
      auto take = [&](Constraint* to, const Constraint& from, double g) {
        to->s = -g;
        to->lambda = from.lambda + alpha * from.dlambda;
        feasible = feasible && to->s > 0.0 && to->lambda > 0.0;
        sum += to->s * to->lambda;
        low = std::min(low, to->s * to->lambda);
      };
      for (int j = 0; j < T_; ++j) {
        feasible = feasible && t_try_[j] > 0.0;
        take(&term_try_[j], term_[j], TermG(x_try_, t_try_, j));
      }
      for (int v = 0; v < N_; ++v) take(&reach_try_[v], reach_[v], ReachG(x_try_, v));
      for (int f = 0; f < F_; ++f) take(&finish_try_[f], finish_[f], FinishG(x_try_, f));
      if (!feasible || low < neighbourhood * sum / M) continue;
      x_.swap(x_try_);
      t_.swap(t_try_);
      for (int j = 0; j < T_; ++j) {
        term_[j].s = term_try_[j].s;
        term_[j].lambda = term_try_[j].lambda;
      }
      for (int v = 0; v < N_; ++v) {
        reach_[v].s = reach_try_[v].s;
        reach_[v].lambda = reach_try_[v].lambda;
      }
      for (int f = 0; f < F_; ++f) {
        finish_[f].s = finish_try_[f].s;
        finish_[f].lambda = finish_try_[f].lambda;
      }
      return alpha;
    }
    return 0.0;
  }

  const FreeWaypoints& free_;
  const std::vector<Term>& terms_;
  const int N_, T_, F_;
  std::vector<Vector2d> x_, x_try_, dx_, rhs_;
  std::vector<Matrix2d> block_, inverse_, coupling_;
  std::vector<double> t_, t_try_, dt_, gt_, htt_, rt_;
  std::vector<Vector2d> hvt_;
  std::vector<Constraint> term_, reach_, finish_, term_try_, reach_try_, finish_try_;
};

}  // namespace

InteriorResult SolveTermsInterior(const FreeWaypoints& free, const std::vector<Term>& terms,
                                  const std::vector<Vector2d>& start, int max_iterations,
                                  double tolerance, const StopCondition& stop) {
  // Waypoints with no term and no finish reach in their subtree do not change the objective:
  // they keep their offsets from their parents (below), and leaving them out keeps the Newton
  // systems nonsingular.
  const int N = static_cast<int>(free.index.size());
  std::vector<char> active(N, 0);
  for (const Term& term : terms) active[term.var] = 1;
  for (const auto& reach : free.finish_reach) active[reach.var] = 1;
  for (int v = N - 1; v >= 0; --v) {
    if (active[v] && free.parent[v] >= 0) active[free.parent[v]] = 1;
  }
  std::vector<int> slot(N, -1);
  FreeWaypoints sub;
  std::vector<Vector2d> sub_start;
  for (int v = 0; v < N; ++v) {
    if (!active[v]) continue;
    slot[v] = static_cast<int>(sub.index.size());
    sub.index.push_back(free.index[v]);
    sub.parent.push_back(free.parent[v] < 0 ? -1 : slot[free.parent[v]]);
    sub.radius.push_back(free.radius[v]);
    sub.origin.push_back(free.parent[v] < 0 ? free.origin[v] : Vector2d::Zero());
    sub_start.push_back(start[v]);
  }
  // A root of the sub-problem whose parent is a fixed waypoint cannot occur: a waypoint's
  // parent is active whenever it is.
  std::vector<Term> sub_terms = terms;
  for (Term& term : sub_terms) term.var = slot[term.var];
  for (const auto& reach : free.finish_reach)
    sub.finish_reach.push_back({slot[reach.var], reach.destination, reach.radius});
  InteriorResult result;
  InteriorSolve solve(sub, sub_terms);
  if (!solve.Start(sub_start)) return result;
  result.ok = true;
  if (sub.index.empty()) {
    // Nothing carries weight: every waypoint keeps its offset.
    result.converged = true;
    result.relative_gap = 0.0;
  } else {
    result.iterations =
        solve.Run(max_iterations, tolerance, stop, &result.converged, &result.relative_gap);
    result.x = solve.x();
  }
  std::vector<Vector2d> x(N);
  for (int v = 0; v < N; ++v) {
    if (active[v]) {
      x[v] = result.x[slot[v]];
      continue;
    }
    // Clipped to 0.98 of the reach, as L-BFGS's start clips it (its gradient there is 0, so
    // L-BFGS returns it so), so that every waypoint returned is strictly inside its disc.
    const Vector2d old_base = free.parent[v] < 0 ? free.origin[v] : start[free.parent[v]];
    const Vector2d base = free.parent[v] < 0 ? free.origin[v] : x[free.parent[v]];
    const Vector2d offset = start[v] - old_base;
    const double most = 0.98 * free.radius[v];
    x[v] = base + (offset.norm() > most ? Vector2d(offset * (most / offset.norm())) : offset);
  }
  result.x = std::move(x);
  return result;
}

}  // namespace hedge::internal
