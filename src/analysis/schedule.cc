// ScheduleOptimizer (include/hedge/schedule.h): the search over checkpoint times.
#include "hedge/schedule.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "analysis/schedule_search.h"
#include "enum_names.h"
#include "model/scenario_rules.h"

namespace hedge {

namespace {
constexpr internal::EnumNames<ScheduleTermination, 4> kScheduleTerminationNames = {{
    {ScheduleTermination::kConverged, "converged"},
    {ScheduleTermination::kTimeLimit, "time_limit"},
    {ScheduleTermination::kEvaluationLimit, "evaluation_limit"},
    {ScheduleTermination::kCancelled, "cancelled"},
}};
static_assert(internal::IsCompleteTable(kScheduleTerminationNames));
}  // namespace

std::string_view ToString(ScheduleTermination termination) {
  return internal::NameOf(kScheduleTerminationNames, termination);
}

ScheduleTermination ParseScheduleTermination(std::string_view text) {
  return internal::ParseName(kScheduleTerminationNames, "schedule termination", text);
}

bool ScheduleOptimizer::Options::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  if (checkpoints < 1) return fail(fmt::format("checkpoints = {}: must be >= 1", checkpoints));
  if (max_checkpoints < 0) {
    return fail(
        fmt::format("max_checkpoints = {}: must be >= 0 (0: one count only)", max_checkpoints));
  }
  if (!std::isfinite(cost)) return fail(fmt::format("cost = {}: must be finite", cost));
  if (!(std::isfinite(horizon) && horizon >= 0)) {
    return fail(
        fmt::format("horizon = {}: must be > 0 (0: the scenario's last checkpoint)", horizon));
  }
  if (!(std::isfinite(min_gap) && min_gap >= 0)) {
    return fail(fmt::format("min_gap = {}: must be >= 0", min_gap));
  }
  if (!(max_seconds >= 0) || std::isnan(max_seconds)) {
    return fail(fmt::format("max_seconds = {}: must be >= 0 (0: no limit)", max_seconds));
  }
  if (max_evaluations < 0) {
    return fail(fmt::format("max_evaluations = {}: must be >= 0 (0: no limit)", max_evaluations));
  }
  if (scan_points < 3) return fail(fmt::format("scan_points = {}: must be >= 3", scan_points));
  if (coarse_scan_points < 3) {
    return fail(fmt::format("coarse_scan_points = {}: must be >= 3", coarse_scan_points));
  }
  if (grid_points < 0) return fail(fmt::format("grid_points = {}: must be >= 0", grid_points));
  if (random_starts < 0)
    return fail(fmt::format("random_starts = {}: must be >= 0", random_starts));
  if (refined_starts < 1)
    return fail(fmt::format("refined_starts = {}: must be >= 1", refined_starts));
  if (max_gradient_iterations < 0) {
    return fail(fmt::format("max_gradient_iterations = {}: must be >= 0", max_gradient_iterations));
  }
  if (!(time_tolerance > 0 && time_tolerance < 1)) {
    return fail(fmt::format("time_tolerance = {}: must be in (0, 1)", time_tolerance));
  }
  if (num_threads < 0)
    return fail(fmt::format("num_threads = {}: must be >= 0 (0: all)", num_threads));
  std::string planner_why;
  if (!planner.IsValid(&planner_why)) return fail("planner." + planner_why);
  return true;
}

std::string ScheduleOptimizer::Summary::BriefReport() const {
  return fmt::format("Schedule search: {}, {} planner solves, {:.3f} s", ToString(termination),
                     evaluations, seconds);
}

std::string ScheduleOptimizer::Summary::FullReport() const {
  return fmt::format(
      "Schedule search summary\n"
      "  termination            {}\n"
      "  message                {}\n"
      "  planner solves         {}\n"
      "  gradient evaluations   {}\n"
      "  gradient steps         {}\n"
      "  seconds                {:.3f}\n",
      ToString(termination), message, evaluations, gradient_evaluations, gradient_steps, seconds);
}

double ScheduleHorizon(const Scenario& scenario, double horizon_option) {
  if (std::isnan(horizon_option) || horizon_option < 0) {
    throw std::invalid_argument(fmt::format("horizon = {}: must be > 0", horizon_option));
  }
  if (horizon_option > 0) return horizon_option;
  if (scenario.checkpoints.empty()) {
    throw std::invalid_argument(
        "the scenario has no checkpoints and no horizon was given: the last checkpoint H is "
        "needed");
  }
  return scenario.checkpoints.back();
}

std::vector<double> EvenlySpacedSchedule(int count, double horizon) {
  std::vector<double> times;
  for (int j = 1; j <= count; ++j) times.push_back(j == count ? horizon : horizon * j / count);
  return times;
}

ScheduleOptimizer::ScheduleOptimizer(Options options) : options_(std::move(options)) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("ScheduleOptimizer::Options: " + why);
}

namespace internal {
namespace {

using Clock = std::chrono::steady_clock;

struct Scored {
  FreeTimes times;
  double value = -std::numeric_limits<double>::infinity();
};

// The search for one count, sharing the evaluator (its cache, budget and stop condition).
class CountSearch {
 public:
  CountSearch(ScheduleEvaluator& evaluator, const ScheduleOptimizer::Options& options,
              const ScheduleBox& box, ScheduleOptimizer::Summary& summary)
      : evaluator_(evaluator), options_(options), box_(box), summary_(summary) {}

  const Scored& best() const { return best_; }

  void Offer(const FreeTimes& times, double value) {
    // Ties go to the earlier schedule so that the result does not depend on thread timing.
    if (value > best_.value) best_ = {times, value};
  }

  std::optional<double> Value(const FreeTimes& times) {
    const auto solved = evaluator_.Solve(times, false);
    if (!solved) return std::nullopt;
    Offer(times, solved->value);
    return solved->value;
  }

  std::vector<Scored> ValueAll(const std::vector<FreeTimes>& schedules) {
    const std::vector<std::optional<double>> values = evaluator_.SolveAll(schedules);
    std::vector<Scored> scored;
    for (std::size_t i = 0; i < schedules.size(); ++i) {
      if (!values[i]) continue;
      scored.push_back({schedules[i], *values[i]});
      Offer(schedules[i], *values[i]);
    }
    return scored;
  }

  // Golden-section search for a maximum of E*(tau_1) in [lo, hi], seeded by the bracket's
  // best point.
  void GoldenSection(double lo, double hi) {
    const double phi = (std::sqrt(5.0) - 1) / 2;
    double a = lo, b = hi;
    double x1 = b - phi * (b - a), x2 = a + phi * (b - a);
    std::optional<double> f1 = Value({x1}), f2 = Value({x2});
    const double tolerance = options_.time_tolerance * box_.horizon;
    while (f1 && f2 && b - a > tolerance) {
      if (*f1 >= *f2) {
        b = x2;
        x2 = x1;
        f2 = f1;
        x1 = b - phi * (b - a);
        f1 = Value({x1});
      } else {
        a = x1;
        x1 = x2;
        f1 = f2;
        x2 = a + phi * (b - a);
        f2 = Value({x2});
      }
    }
  }

  // Projected gradient ascent on E* from `start`, each trial point re-planned; accepts a step
  // only when the planner's value rises.
  void GradientAscent(const FreeTimes& start) {
    std::optional<ScheduleEvaluator::Evaluated> current = evaluator_.Solve(start, true);
    if (!current) return;
    Offer(start, current->value);
    FreeTimes x = start;
    const double tolerance = options_.time_tolerance * box_.horizon;
    double scale = 0.05 * box_.horizon / std::max(1, box_.free);  // first step's largest move
    for (int iteration = 0; iteration < options_.max_gradient_iterations; ++iteration) {
      if (evaluator_.StopReason()) return;
      const std::vector<double> gradient = ScheduleGradient(
          *current->plan, box_, 1e-6 * box_.horizon, &summary_.gradient_evaluations);
      double largest = 0.0;
      for (double g : gradient) largest = std::max(largest, std::abs(g));
      if (!(largest > 0) || !std::isfinite(largest)) return;
      bool accepted = false;
      for (int trial = 0; trial < 12 && !accepted; ++trial) {
        if (evaluator_.StopReason()) return;
        FreeTimes y = x;
        for (int j = 0; j < box_.free; ++j) y[j] += scale / largest * gradient[j];
        y = box_.Project(y);
        double moved = 0.0;
        for (int j = 0; j < box_.free; ++j) moved = std::max(moved, std::abs(y[j] - x[j]));
        if (moved <= tolerance) return;  // converged: the projected step vanished
        std::optional<ScheduleEvaluator::Evaluated> next = evaluator_.Solve(y, true);
        if (!next) return;
        Offer(y, next->value);
        if (next->value > current->value + 1e-13 * (1 + std::abs(current->value))) {
          x = std::move(y);
          current = std::move(next);
          scale *= 2;
          accepted = true;
          ++summary_.gradient_steps;
        } else {
          scale /= 4;
        }
      }
      if (!accepted) return;
    }
  }

 private:
  ScheduleEvaluator& evaluator_;
  const ScheduleOptimizer::Options& options_;
  const ScheduleBox& box_;
  ScheduleOptimizer::Summary& summary_;
  Scored best_;
};

// Indices of the local maxima of a scan, best first.
std::vector<int> LocalMaxima(const std::vector<Scored>& scan) {
  std::vector<int> maxima;
  const int n = static_cast<int>(scan.size());
  for (int i = 0; i < n; ++i) {
    const bool left = i == 0 || scan[i].value >= scan[i - 1].value;
    const bool right = i == n - 1 || scan[i].value >= scan[i + 1].value;
    if (left && right) maxima.push_back(i);
  }
  std::stable_sort(maxima.begin(), maxima.end(),
                   [&](int a, int b) { return scan[a].value > scan[b].value; });
  return maxima;
}

class Search {
 public:
  Search(const Scenario& scenario, double horizon, const ScheduleOptimizer::Options& options,
         const StopCondition& stop, ScheduleOptimizer::Result& result)
      : scenario_(scenario),
        horizon_(horizon),
        options_(options),
        evaluator_(scenario, horizon, options, stop),
        result_(result) {}

  ScheduleEvaluator& evaluator() { return evaluator_; }

  ScheduleBox BoxFor(int count) const {
    ScheduleBox box;
    box.horizon = horizon_;
    box.free = count - 1;
    box.gap = std::max(options_.min_gap, 1e-6 * horizon_);
    return box;
  }

  // The best schedule of `count` checkpoints, given the best of count - 1 (empty for count <= 2).
  // `coarse`: only a start for a larger count (Options::coarse_scan_points).
  Scored BestOf(int count, const FreeTimes& coarser, bool record_landscape, bool coarse) {
    const ScheduleBox box = BoxFor(count);
    ScheduleOptimizer::Options effort = options_;
    if (coarse) {
      effort.scan_points = std::min(options_.scan_points, options_.coarse_scan_points);
      effort.refined_starts = 1;
      effort.time_tolerance = std::max(options_.time_tolerance, 1e-4);
    }
    if (count == 1) {
      const auto one = evaluator_.Solve({}, false, true);
      return {{}, one->value};
    }
    CountSearch search(evaluator_, effort, box, result_.summary);
    // Evenly spaced first and always: every count has a value even when stopped at once.
    const FreeTimes even = box.Project(Free(EvenlySpacedSchedule(count, horizon_)));
    search.Offer(even, evaluator_.Solve(even, false, true)->value);
    if (count == 2) return ScanOneTime(&search, effort, box, record_landscape);
    std::vector<Scored> scored = search.ValueAll(NestedStarts(box, coarser, count));
    const std::vector<Scored> grid_scored = search.ValueAll(ScanPoints(box, count));
    if (count == 3 && options_.grid_points > 0 && record_landscape) RecordHeatMap(box, grid_scored);
    scored.insert(scored.end(), grid_scored.begin(), grid_scored.end());
    scored.push_back({even, search.best().value});
    RefineDistinct(&search, std::move(scored), box, effort.refined_starts);
    return search.best();
  }

  // Two checkpoints, one free time: a scan of it, each local maximum refined by golden section
  // (at most effort.refined_starts of them).
  Scored ScanOneTime(CountSearch* search, const ScheduleOptimizer::Options& effort,
                     const ScheduleBox& box, bool record_landscape) {
    std::vector<FreeTimes> points;
    const int n = effort.scan_points;
    for (int i = 0; i < n; ++i) {
      points.push_back({box.Lower(0) + (box.Upper(0) - box.Lower(0)) * i / (n - 1)});
    }
    const std::vector<Scored> scan = search->ValueAll(points);
    int refined = 0;
    for (int i : LocalMaxima(scan)) {
      if (refined++ >= effort.refined_starts) break;
      const double lo = i > 0 ? scan[i - 1].times[0] : box.Lower(0);
      const double hi = i + 1 < static_cast<int>(scan.size()) ? scan[i + 1].times[0] : box.Upper(0);
      search->GoldenSection(lo, hi);
    }
    if (record_landscape) {
      for (const Scored& s : scan) result_.landscape.push_back({s.times[0], s.value});
      result_.landscape.push_back({search->best().times[0], search->best().value});
      std::sort(result_.landscape.begin(), result_.landscape.end());
    }
    return search->best();
  }

  // Starts from what is known: the coarser best with one checkpoint inserted in every gap, and
  // the scenario's own schedule.
  std::vector<FreeTimes> NestedStarts(const ScheduleBox& box, const FreeTimes& coarser,
                                      int count) const {
    std::vector<FreeTimes> starts;
    for (int gap = 0; gap <= static_cast<int>(coarser.size()); ++gap) {
      const double before = gap == 0 ? 0.0 : coarser[gap - 1];
      const double after = gap == static_cast<int>(coarser.size()) ? horizon_ : coarser[gap];
      FreeTimes nested = coarser;
      nested.insert(nested.begin() + gap, 0.5 * (before + after));
      starts.push_back(box.Project(nested));
    }
    if (scenario_.num_checkpoints() == count && scenario_.checkpoints.back() == horizon_) {
      const FreeTimes given = Free(scenario_.checkpoints);
      if (box.Allows(given)) starts.push_back(given);
    }
    return starts;
  }

  // Starts from nothing: a grid (K = 3, the heat map's points) or random schedules (K > 3).
  std::vector<FreeTimes> ScanPoints(const ScheduleBox& box, int count) const {
    std::vector<FreeTimes> grid;
    if (count == 3 && options_.grid_points > 0) {
      const int n = options_.grid_points;
      const double lo = box.Lower(0), hi = box.Upper(1);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const FreeTimes t = {lo + (hi - lo) * i / (n - 1), lo + (hi - lo) * j / (n - 1)};
          if (box.Allows(t)) grid.push_back(t);
        }
      }
      return grid;
    }
    std::mt19937_64 random(static_cast<std::uint64_t>(count));
    for (int r = 0; r < options_.random_starts; ++r) {
      // Sorted uniform times in the gap-shifted box are uniform over the allowed schedules.
      FreeTimes y(box.free);
      std::uniform_real_distribution<double> shifted(box.gap, horizon_ - box.gap * box.free);
      for (double& t : y) t = shifted(random);
      std::sort(y.begin(), y.end());
      for (int j = 0; j < box.free; ++j) y[j] += box.gap * j;
      grid.push_back(box.Project(y));
    }
    return grid;
  }

  // Refines the best `count` distinct starts (more than 1% of H apart in some checkpoint) by
  // gradient ascent.
  void RefineDistinct(CountSearch* search, std::vector<Scored> scored, const ScheduleBox& box,
                      int count) const {
    std::stable_sort(scored.begin(), scored.end(),
                     [](const Scored& a, const Scored& b) { return a.value > b.value; });
    std::vector<FreeTimes> refined;
    for (const Scored& s : scored) {
      if (static_cast<int>(refined.size()) >= count) break;
      bool distinct = true;
      for (const FreeTimes& r : refined) {
        double apart = 0.0;
        for (int j = 0; j < box.free; ++j) apart = std::max(apart, std::abs(r[j] - s.times[j]));
        if (apart < 0.01 * horizon_) distinct = false;
      }
      if (!distinct) continue;
      refined.push_back(s.times);
      search->GradientAscent(s.times);
    }
  }

  FreeTimes Free(const std::vector<double>& checkpoints) const {
    return FreeTimes(checkpoints.begin(), checkpoints.end() - 1);
  }

 private:
  void RecordHeatMap(const ScheduleBox& box, const std::vector<Scored>& grid) {
    const int n = options_.grid_points;
    const double lo = box.Lower(0), hi = box.Upper(1);
    ScheduleOptimizer::HeatMap& map = result_.heat_map;
    map.tau.clear();
    for (int i = 0; i < n; ++i) map.tau.push_back(lo + (hi - lo) * i / (n - 1));
    map.value.assign(static_cast<std::size_t>(n) * n, std::numeric_limits<double>::quiet_NaN());
    for (const Scored& s : grid) {
      const int i = static_cast<int>(std::lround((s.times[0] - lo) / (hi - lo) * (n - 1)));
      const int j = static_cast<int>(std::lround((s.times[1] - lo) / (hi - lo) * (n - 1)));
      map.value[static_cast<std::size_t>(i) * n + j] = s.value;
    }
  }

  const Scenario& scenario_;
  double horizon_;
  const ScheduleOptimizer::Options& options_;
  ScheduleEvaluator evaluator_;
  ScheduleOptimizer::Result& result_;
};

}  // namespace
}  // namespace internal

namespace {

// Rough work estimate for the progress bar: a scan, its refinement, starts and descents.
std::int64_t PlannedWork(const ScheduleOptimizer::Options& options, int top) {
  std::int64_t work = 0;
  for (int k = 2; k <= top; ++k) {
    const bool coarse = k < top && options.max_checkpoints == 0;
    work += k == 2
                ? (coarse ? options.coarse_scan_points + 15 : options.scan_points + 80)
                : (k == 3 ? options.grid_points * options.grid_points / 2 : options.random_starts) +
                      k + options.refined_starts * 30;
  }
  return work;
}

std::string TerminationMessage(ScheduleTermination termination,
                               const ScheduleOptimizer::Options& options) {
  switch (termination) {
    case ScheduleTermination::kConverged:
      return "every refinement converged";
    case ScheduleTermination::kTimeLimit:
      return fmt::format(
          "stopped by the time limit (max_seconds = {}): the best schedule found so far",
          options.max_seconds);
    case ScheduleTermination::kEvaluationLimit:
      return fmt::format(
          "stopped after max_evaluations = {} planner solves: the best schedule found so far",
          options.max_evaluations);
    case ScheduleTermination::kCancelled:
      return "cancelled: the best schedule found so far";
  }
  return "";
}

}  // namespace

ScheduleOptimizer::Result ScheduleOptimizer::Optimize(const Scenario& scenario,
                                                      const StopCondition& stop) const {
  const auto start = std::chrono::steady_clock::now();
  internal::ThrowIfInvalid(scenario);
  const double horizon = ScheduleHorizon(scenario, options_.horizon);
  const int top = options_.max_checkpoints > 0 ? options_.max_checkpoints : options_.checkpoints;
  if (options_.min_gap * top > horizon * (1 + 1e-12)) {
    throw std::invalid_argument(fmt::format(
        "min_gap = {}: {} checkpoints at least {} apart do not fit before the horizon {}",
        options_.min_gap, top, options_.min_gap, horizon));
  }
  Result result;
  result.horizon = horizon;
  internal::Search search(scenario, horizon, options_, stop, result);
  internal::ScheduleEvaluator& evaluator = search.evaluator();
  evaluator.SetPlannedWork(PlannedWork(options_, top));
  std::vector<std::string> notes;
  internal::FreeTimes coarser;
  double coarser_value = -std::numeric_limits<double>::infinity();
  internal::Scored chosen;
  for (int count = 1; count <= top; ++count) {
    const bool last = count == top;
    const bool table = options_.max_checkpoints > 0;
    internal::Scored best = search.BestOf(count, coarser, last || table, !last && !table);
    ScheduleCount row;
    row.count = count;
    if (count > 1 && best.value < coarser_value) {
      // A checkpoint added can only help: the planner's value of the nested schedule stands in.
      internal::FreeTimes nested = coarser;
      nested.push_back(0.5 * ((coarser.empty() ? 0.0 : coarser.back()) + horizon));
      nested = search.BoxFor(count).Project(nested);
      const auto solved = evaluator.Solve(nested, false, true);
      notes.push_back(fmt::format(
          "count {}: the search ended at {:.9g}, below count {}'s {:.9g}; took the nested schedule "
          "({:.9g})",
          count, best.value, count - 1, coarser_value, solved->value));
      if (solved->value > best.value) best = {nested, solved->value};
      row.nested = true;
    }
    row.best = {evaluator.Checkpoints(best.times), best.value};
    row.net_reward = best.value - options_.cost * (count - 1);
    const std::vector<double> even = EvenlySpacedSchedule(count, horizon);
    row.evenly_spaced = {even, evaluator.Solve(search.Free(even), false, true)->value};
    result.by_count.push_back(row);
    coarser = best.times;
    coarser_value = best.value;
    if (last) chosen = best;
  }
  if (options_.max_checkpoints > 0) {
    const ScheduleCount* winner = &result.by_count.front();
    for (const ScheduleCount& row : result.by_count) {
      if (row.net_reward > winner->net_reward) winner = &row;
    }
    result.best_count = winner->count;
    chosen = {search.Free(winner->best.checkpoints), winner->best.expected_reward};
  } else {
    result.best_count = top;
  }
  const int count = result.best_count;
  result.best = {evaluator.Checkpoints(chosen.times), chosen.value};
  result.plan = *evaluator.PlanOf(chosen.times);
  const std::vector<double> even = EvenlySpacedSchedule(count, horizon);
  result.evenly_spaced = {even, evaluator.Solve(search.Free(even), false, true)->value};
  if (scenario.num_checkpoints() == count && scenario.checkpoints.back() == horizon) {
    result.given =
        ScheduleValue{scenario.checkpoints,
                      evaluator.Solve(search.Free(scenario.checkpoints), false, true)->value};
  }
  Summary& summary = result.summary;
  summary.evaluations = evaluator.evaluations();
  const std::optional<ScheduleTermination> stopped = evaluator.StopReason();
  summary.termination = stopped.value_or(ScheduleTermination::kConverged);
  summary.message = TerminationMessage(summary.termination, options_);
  for (const std::string& note : notes) summary.message += "; " + note;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace hedge
