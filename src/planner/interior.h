// A primal-dual interior-point solve of one continuous problem of the surrogate (surrogate.h):
// the weighted sum of distances over the reach discs, as a smooth convex program in the
// waypoints' positions with one epigraph variable per term. Its Newton systems are trees of
// 2 x 2 blocks, so an iteration costs O(waypoints + terms), and it converges where L-BFGS
// through the disc map creeps or stops short: at a waypoint whose optimum is a destination (a
// kink) and on a rim where the disc map's radial derivative vanishes.
//
// The planner runs it with Planner::Options::interior_point (unset, for teams that can finish
// early: docs/benchmarks.md, "An interior-point solve"). It needs a strictly feasible start, which
// it looks for only by pulling the start's offsets in, and from a cold start it takes 15-50
// iterations where a warm L-BFGS takes a few.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "hedge/stop_condition.h"
#include "planner/surrogate.h"

namespace hedge::internal {

struct InteriorResult {
  // False: no strictly feasible start was found (a finish reach that leaves no interior); x
  // is then empty.
  bool ok = false;
  bool converged = false;  // the duality gap met the tolerance
  int iterations = 0;
  // The duality gap over the terms' size (sum of |constant| + weight x reach, the scale of their
  // value) where it stopped: once the dual residual has vanished, a bound on how far the value
  // is below the optimum. (The planner passes its function tolerance, or 1e-12 if smaller.)
  double relative_gap = INFINITY;
  std::vector<Eigen::Vector2d> x;  // the free waypoints' positions, strictly inside every disc
};

// Minimises the terms' weighted distance sum (maximises their value) over `free`'s discs and
// finish reaches, from `start` (positions, pulled strictly inside), until the relative gap is
// at most `tolerance` (1e-12 is about the floor in double precision), `max_iterations` or
// `stop`. Waypoints with no term or finish reach below them keep their offsets from their
// parents, as they do under L-BFGS.
InteriorResult SolveTermsInterior(const FreeWaypoints& free, const std::vector<Term>& terms,
                                  const std::vector<Eigen::Vector2d>& start, int max_iterations,
                                  double tolerance, const StopCondition& stop = {});

}  // namespace hedge::internal
