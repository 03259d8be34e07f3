#include "analysis/schedule_search.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "hedge/evaluate.h"
#include "hedge/policy.h"

namespace hedge::internal {

FreeTimes ScheduleBox::Project(const FreeTimes& times) const {
  // y_i = x_i - i * gap must be non-decreasing within [gap, H - free * gap]: pool adjacent
  // violators, then clip (the projection onto a bounded monotone cone).
  const int n = static_cast<int>(times.size());
  std::vector<double> level;
  std::vector<int> width;
  for (int i = 0; i < n; ++i) {
    level.push_back(times[i] - gap * i);
    width.push_back(1);
    while (level.size() > 1 && level[level.size() - 2] > level.back()) {
      const double w1 = width[width.size() - 2], w2 = width.back();
      const double merged = (level[level.size() - 2] * w1 + level.back() * w2) / (w1 + w2);
      level.pop_back();
      width.pop_back();
      level.back() = merged;
      width.back() += static_cast<int>(w2);
    }
  }
  FreeTimes result;
  const double lo = gap, hi = horizon - gap * free;
  for (std::size_t b = 0; b < level.size(); ++b) {
    for (int k = 0; k < width[b]; ++k) {
      const int i = static_cast<int>(result.size());
      result.push_back(std::clamp(level[b], lo, hi) + gap * i);
    }
  }
  // Rounding in the shift must not break the order.
  for (int i = 0; i < n; ++i) result[i] = std::clamp(result[i], Lower(i), Upper(i));
  for (int i = 1; i < n; ++i) result[i] = std::max(result[i], result[i - 1] + gap);
  return result;
}

bool ScheduleBox::Allows(const FreeTimes& times) const {
  if (static_cast<int>(times.size()) != free) return false;
  double previous = 0.0;
  for (int i = 0; i < free; ++i) {
    if (!(times[i] - previous >= gap * (1 - 1e-9))) return false;
    previous = times[i];
  }
  return horizon - previous >= gap * (1 - 1e-9);
}

ScheduleEvaluator::ScheduleEvaluator(const Scenario& scenario, double horizon,
                                     const ScheduleOptimizer::Options& options,
                                     const StopCondition& stop)
    : scenario_(scenario),
      horizon_(horizon),
      options_(options),
      stop_(stop.WithBudget(options.max_seconds)),
      threads_(options.num_threads > 0
                   ? options.num_threads
                   : std::max(1, static_cast<int>(std::thread::hardware_concurrency()))) {}

std::vector<double> ScheduleEvaluator::Checkpoints(const FreeTimes& times) const {
  std::vector<double> checkpoints = times;
  checkpoints.push_back(horizon_);
  return checkpoints;
}

Plan ScheduleEvaluator::SolveWithPlanner(const FreeTimes& times, int threads) const {
  Scenario scenario = scenario_;
  scenario.checkpoints = Checkpoints(times);
  Planner::Options options = options_.planner;
  options.num_threads = std::max(1, threads);
  // The inner solve ends with the search (its plan is still drivable and exactly valued).
  const double left = stop_.SecondsLeft();
  if (std::isfinite(left)) {
    const double budget = std::max(left, 1e-3);
    // A planner budget of 0 means no limit.
    options.max_seconds = options.max_seconds > 0 ? std::min(budget, options.max_seconds) : budget;
  }
  // The stop condition itself too, not only its time: a cancellation must end the plan under
  // way, not wait for it.
  return Planner(options).Solve(scenario, stop_);
}

std::optional<ScheduleTermination> ScheduleEvaluator::StopReason() const {
  switch (stop_.Check()) {
    case StopCondition::Reason::kCancelled:
      return ScheduleTermination::kCancelled;
    case StopCondition::Reason::kDeadline:
      return ScheduleTermination::kTimeLimit;
    case StopCondition::Reason::kNone:
      break;
  }
  if (budget_spent_.load()) return ScheduleTermination::kEvaluationLimit;
  return std::nullopt;
}

bool ScheduleEvaluator::TryReserve() {
  if (StopReason()) return false;
  const std::int64_t before = evaluations_.fetch_add(1);
  if (options_.max_evaluations > 0 && before >= options_.max_evaluations) {
    evaluations_.fetch_sub(1);
    budget_spent_ = true;
    return false;
  }
  return true;
}

void ScheduleEvaluator::Report() {
  if (!options_.progress) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const std::int64_t done = evaluations_.load();
  options_.progress(done, std::max(done, planned_work_.load()));
}

std::optional<ScheduleEvaluator::Evaluated> ScheduleEvaluator::Solve(const FreeTimes& times,
                                                                     bool want_plan, bool force) {
  if (!want_plan) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (const auto hit = cache_.find(times); hit != cache_.end()) return Evaluated{hit->second, {}};
  }
  if (force) {
    evaluations_.fetch_add(1);
  } else if (!TryReserve()) {
    return std::nullopt;
  }
  auto plan = std::make_shared<const Plan>(SolveWithPlanner(times, threads_));
  const double value = plan->evaluation.expected_reward;
  Keep(times, plan);
  Report();
  return Evaluated{value, want_plan ? plan : nullptr};
}

void ScheduleEvaluator::Keep(const FreeTimes& times, std::shared_ptr<const Plan> plan) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double value = plan->evaluation.expected_reward;
  cache_.emplace(times, value);
  // Ties keep the earlier schedule in order of times, so that threads' timing cannot choose.
  if (!best_plan_ || value > best_plan_->evaluation.expected_reward ||
      (value == best_plan_->evaluation.expected_reward && times < best_times_)) {
    best_times_ = times;
    best_plan_ = std::move(plan);
  }
}

std::shared_ptr<const Plan> ScheduleEvaluator::PlanOf(const FreeTimes& times) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (best_plan_ && best_times_ == times) return best_plan_;
  }
  return Solve(times, true, true)->plan;
}

std::vector<std::optional<double>> ScheduleEvaluator::SolveAll(
    const std::vector<FreeTimes>& schedules) {
  std::vector<std::optional<double>> values(schedules.size());
  const int count = static_cast<int>(schedules.size());
  const int threads = std::max(1, std::min(threads_, count));
  std::atomic<int> next{0};
  auto work = [&] {
    for (int i = next.fetch_add(1); i < count; i = next.fetch_add(1)) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (const auto hit = cache_.find(schedules[i]); hit != cache_.end()) {
          values[i] = hit->second;
          continue;
        }
      }
      if (!TryReserve()) return;
      // One planner thread per concurrent solve: the scan is the parallel part.
      auto plan =
          std::make_shared<const Plan>(SolveWithPlanner(schedules[i], threads == 1 ? threads_ : 1));
      const double value = plan->evaluation.expected_reward;
      Keep(schedules[i], std::move(plan));
      values[i] = value;
      Report();
    }
  };
  if (threads == 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work);
    for (std::thread& thread : pool) thread.join();
  }
  return values;
}

namespace {

// The plan's scaled offsets s = (w - p) / R per decision node and robot (laid out as the
// policy's waypoints).
std::vector<Eigen::Vector2d> ScaledOffsets(const Plan& plan) {
  const Scenario& s = plan.scenario;
  const BeliefTree& tree = plan.tree;
  std::vector<Eigen::Vector2d> offsets(plan.policy.waypoints.size(), Eigen::Vector2d::Zero());
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!Contains(node.alive, i) || Contains(node.finishing, i)) continue;
      const double reach = ReachRadius(s, tree, id, i);
      if (!(reach > 0)) continue;
      const std::size_t at = static_cast<std::size_t>(node.decision_index) * s.num_robots() + i;
      offsets[at] = (plan.policy.waypoints[at] - PositionAt(s, tree, plan.policy, id, i)) / reach;
    }
  }
  return offsets;
}

std::optional<double> ValueWithOffsets(const Plan& plan,
                                       const std::vector<Eigen::Vector2d>& offsets,
                                       const std::vector<double>& checkpoints) {
  Scenario scenario = plan.scenario;
  scenario.checkpoints = checkpoints;
  const BeliefTree& old_tree = plan.tree;
  // The same finish orders at the same knowledge states: the tree's shape does not depend on
  // the times, so node ids match.
  const BeliefTree::FinishRule same_finishes = [&](const BeliefTree&, const BeliefNode& node) {
    std::vector<FinishOrder> orders;
    if (node.id >= old_tree.num_nodes() || old_tree.node(node.id).decision_index < 0) return orders;
    for (int i = 0; i < scenario.num_robots(); ++i) {
      const int d = old_tree.FinishDestination(node.id, i);
      if (d >= 0) orders.push_back({i, d});
    }
    return orders;
  };
  BeliefTree::Options tree_options;
  tree_options.max_nodes = std::max<std::int64_t>(tree_options.max_nodes, old_tree.num_nodes());
  tree_options.max_decision_nodes =
      std::max<std::int64_t>(tree_options.max_decision_nodes, old_tree.num_decision_nodes());
  const BeliefTree tree = BeliefTree::Build(scenario, tree_options, same_finishes);
  if (tree.num_nodes() != old_tree.num_nodes()) return std::nullopt;
  Policy policy = plan.policy;
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    for (int i = 0; i < scenario.num_robots(); ++i) {
      if (!Contains(node.alive, i)) continue;
      const std::size_t at =
          static_cast<std::size_t>(node.decision_index) * scenario.num_robots() + i;
      // Parents come first, so the position uses the already moved waypoint above.
      const Eigen::Vector2d from = PositionAt(scenario, tree, policy, id, i);
      policy.waypoints[at] = Contains(node.finishing, i)
                                 ? from
                                 : from + ReachRadius(scenario, tree, id, i) * offsets[at];
    }
  }
  if (!IsDrivable(scenario, tree, policy, nullptr)) return std::nullopt;
  return Evaluate(scenario, tree, policy).expected_reward;
}

}  // namespace

std::optional<double> ValueAtFixedOffsets(const Plan& plan,
                                          const std::vector<double>& checkpoints) {
  return ValueWithOffsets(plan, ScaledOffsets(plan), checkpoints);
}

std::vector<double> ScheduleGradient(const Plan& plan, const ScheduleBox& box, double step,
                                     std::int64_t* evaluations) {
  const std::vector<Eigen::Vector2d> offsets = ScaledOffsets(plan);
  const std::vector<double>& at = plan.scenario.checkpoints;
  const std::optional<double> centre = ValueWithOffsets(plan, offsets, at);
  if (evaluations) ++*evaluations;
  std::vector<double> gradient(box.free, 0.0);
  for (int j = 0; j < box.free; ++j) {
    // Stay strictly between the neighbours.
    const double before = j == 0 ? 0.0 : at[j - 1];
    const double h = std::min(step, 0.25 * std::min(at[j] - before, at[j + 1] - at[j]));
    std::vector<double> up = at, down = at;
    up[j] += h;
    down[j] -= h;
    const std::optional<double> plus = ValueWithOffsets(plan, offsets, up);
    const std::optional<double> minus = ValueWithOffsets(plan, offsets, down);
    if (evaluations) *evaluations += 2;
    if (plus && minus) {
      gradient[j] = (*plus - *minus) / (2 * h);
    } else if (plus && centre) {
      gradient[j] = (*plus - *centre) / h;
    } else if (minus && centre) {
      gradient[j] = (*centre - *minus) / h;
    }
  }
  return gradient;
}

}  // namespace hedge::internal
