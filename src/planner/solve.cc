#include "hedge/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "hedge/baselines.h"
#include "hedge/io/names.h"
#include "enum_names.h"
#include "model/evaluate_internal.h"
#include "model/policy_rules.h"
#include "model/scenario_rules.h"
#include "planner/alternation.h"
#include "planner/parallel.h"
#include "planner/searches.h"
#include "planner/solve.h"
#include "planner/starts.h"

namespace hedge {
namespace internal {
namespace {

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The starts of one solve, each with the assignment it holds in its first round (none for the
// reactive and coarse-to-fine starts).
struct Starts {
  // A start on the shared tree has an empty tree of its own here (only its policy).
  std::vector<PolicyTree> trees;
  std::vector<bool> on_shared;
  // When nobody can reach a destination before the last checkpoint, no start sends anyone to
  // finish, so every start's tree is this one: built once, and not copied for each start (at
  // 10 robots x 2 checkpoints, 60,053 nodes, building or copying it for each of the 26 starts
  // took a quarter of a 2 s budget). Finish orders are then never searched, so no start's
  // tree changes.
  std::optional<BeliefTree> shared;
  std::vector<std::vector<int>> assignments;
  std::vector<int> held;  // index into assignments, or -1
  // Whether the coarse levels gave starts: then only nearby choices are in question.
  bool coarse = false;

  const std::vector<int>* Held(std::size_t s) const {
    return held[s] < 0 ? nullptr : &assignments[held[s]];
  }
  const BeliefTree& Tree(std::size_t s) const { return on_shared[s] ? *shared : trees[s].tree; }
  PolicyTree Copy(std::size_t s) const { return {Tree(s), trees[s].policy}; }
  void Add(PolicyTree pt, bool shares) {
    trees.push_back(std::move(pt));
    on_shared.push_back(shares);
  }
};

// Every start heads straight for its assignment (finishing on arrival); robots a start leaves
// unassigned (more robots than destinations) wait where they are.
Starts MakeStarts(const Planner::Options& options, const Scenario& scenario,
                  const StopCondition& stop, ProgressReporter* progress) {
  const int n = scenario.num_robots();
  Starts starts;
  std::vector<Eigen::Vector2d> starts_at;
  for (const Robot& robot : scenario.robots) starts_at.push_back(robot.start);
  starts.assignments = CandidateAssignments(
      scenario, FullSet(n), starts_at,
      n == 0 ? 0 : FullSet<DestinationSet>(scenario.num_destinations()), options.max_starts);
  const int k = scenario.num_checkpoints();
  const bool finishes = CanFinishEarly(scenario);
  // Robots that can only arrive at the last checkpoint itself (Figure 14's r2 over horizon 10)
  // gain nothing from finish orders, so past kStraightStartsUpTo the coarse levels apply to
  // them too (k = 1,024: 136 -> 31 ms, the same plan to 1e-14). Below, the straight starts and
  // the finish search stay: there they took 2-5 ms where the coarse levels took 5-31 ms.
  starts.coarse = n == 2 && k > options.coarse_to_fine_checkpoints &&
                  (!finishes || (k > kStraightStartsUpTo && !CanFinishBeforeLast(scenario)));
  // With a coarse start the coarse levels have tried these too (and handed up the best plan
  // of each set of choices they reached), but a plan that only wins with this level's news
  // can be out of their reach: up to kStraightStartsUpTo checkpoints, where they cost
  // milliseconds, the straight starts run here as well.
  const bool straight_starts = !starts.coarse || k <= kStraightStartsUpTo;
  if (straight_starts) {
    // Each start decides its waypoints on the shared tree; one that does send someone to
    // finish (rounding at the rim of a reach) builds its own.
    if (!finishes) starts.shared = BeliefTree::Build(scenario, options.tree);
    const auto start_from = [&](const MoveRule& rule, auto&& build) {
      PolicyTree pt;
      if (starts.shared && PolicyOnTree(scenario, *starts.shared, rule, &pt.policy)) {
        starts.Add(std::move(pt), true);
      } else {
        starts.Add(build(), false);
      }
    };
    for (std::size_t s = 0; s < starts.assignments.size(); ++s) {
      // Past the stop condition one start is enough.
      if (s > 0 && stop.ShouldStop()) break;
      start_from(StraightRule(scenario, starts.assignments[s]),
                 [&] { return StraightPolicy(scenario, starts.assignments[s], options.tree); });
      starts.held.push_back(static_cast<int>(s));
    }
    // The usual replan-on-news policy is a start too, so that the plan is never worse than it.
    // Its leaves follow docs/model.md's rules here, which can only raise its value.
    if (starts.trees.empty() || !stop.ShouldStop()) {
      start_from(ReactiveRule(scenario), [&] {
        PolicyTree reactive = ReactivePolicy(scenario, options.tree);
        reactive.policy.routes.clear();
        return reactive;
      });
      starts.held.push_back(-1);
    }
  }
  // Many checkpoints: two robots' choices cannot be enumerated any more, so the plans for
  // every other checkpoint (recursively) give the starts, their paths followed at the same
  // pace: the coarse level's best few plans with distinct discrete choices, so that choices
  // that only win with more news are still tried. The start from the coarse
  // optimum is already as good as it (news arrives more often, and a lone survivor is never
  // worse off driving straight from where it is), so adding checkpoints between existing ones
  // never lowers the expected reward.
  if (starts.coarse) {
    if (progress) progress->Stage("coarse levels", 0);
    for (PolicyTree& chain : CoarseToFineStarts(options, scenario, stop)) {
      starts.Add(std::move(chain), false);
      starts.held.push_back(-1);
    }
  }
  return starts;
}

struct StartResult {
  double value = -INFINITY;
  bool converged = false;
  int rounds = 0;
  SolveStats stats;
};

// The discrete choices of a plan: its leaves' destinations and its finish orders. Two starts
// that reach the same key hold the same plan (the continuous part is concave).
std::vector<int> DiscreteKey(const Scenario& scenario, const BeliefTree& tree,
                             const Policy& policy) {
  std::vector<int> key = ChoicesOf(scenario, tree, policy);
  for (const auto& [state, orders] : OrdersOf(tree)) {
    key.push_back(-1);
    for (RobotSet alive : state) key.push_back(static_cast<int>(alive));
    for (const FinishOrder& order : orders) {
      key.push_back(order.robot);
      key.push_back(order.destination);
    }
  }
  return key;
}

// Indices of the best `count` starts with distinct discrete choices, best first (ties: lower
// index first, so the result does not depend on the threads). A start the stop condition
// skipped (value -infinity) comes last and is only listed when too few others are distinct.
std::vector<int> BestDistinct(const Scenario& scenario, const Starts& starts,
                              const std::vector<StartResult>& results, int count,
                              const std::vector<Policy>* policies = nullptr) {
  std::vector<int> order(starts.trees.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return results[a].value > results[b].value; });
  std::vector<std::vector<int>> seen;
  std::vector<int> best;
  for (int s : order) {
    if (static_cast<int>(best.size()) == count) break;
    std::vector<int> key =
        DiscreteKey(scenario, starts.Tree(s), policies ? (*policies)[s] : starts.trees[s].policy);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
    seen.push_back(std::move(key));
    best.push_back(s);
  }
  return best;
}

// Whether RunStarts screens its starts (Options::max_refined_starts): teams of three or more,
// two or more checkpoints, more starts than it refines. Two robots keep every start's full
// alternation, whose plans the thesis' numbers and the two-robot comparisons rest on. With one
// checkpoint the first round did not rank the starts well (12 and 14 robots: two plans 0.5%
// lower of 15), and the starts cost little there.
bool UsesScreening(const Planner::Options& options, const Scenario& scenario, int num_starts) {
  return options.max_refined_starts > 0 && scenario.num_robots() >= 3 &&
         scenario.num_checkpoints() >= 2 && num_starts > options.max_refined_starts;
}

// Alternates every start, then searches the finish orders of the best few. Starts are
// independent: each thread takes every num_threads-th one and writes only its own slots, so the
// result does not depend on the number of threads.
std::vector<StartResult> RunStarts(const Planner::Options& options, const Scenario& scenario,
                                   Starts* starts, const StopCondition& stop,
                                   ProgressReporter* progress) {
  // Finish orders that can only complete at tau_k cannot raise the plan (CanFinishBeforeLast).
  const bool finishes = CanFinishBeforeLast(scenario);
  // From a coarse plan only the nearby choices are in question: alternation finds them
  // without enumerating every combination.
  Planner::Options refine = options;
  refine.max_enumerated_choices = 1;
  std::vector<StartResult> results(starts->trees.size());
  for (StartResult& r : results) r.stats.stop = stop;
  const int threads = ThreadCount(options.num_threads);
  const Planner::Options& full = starts->coarse ? refine : options;
  const int num = static_cast<int>(results.size());
  if (progress) progress->Stage("starts", num);
  std::vector<int> refined(num);
  std::iota(refined.begin(), refined.end(), 0);
  // Screening: each start's first round, on a copy, ranks it; the best few distinct ones are
  // then alternated in full from where they began (the same plans as before for those), the
  // rest keep their first round. A start that ranks low after its first round seldom wins, and
  // the rounds of the slow starts were most of the starts' cost (random 3 x 40 serial 2: 7.2 of
  // 7.2 CPU s, 0.7 with 8 refined, the same plan).
  std::vector<Policy> screened;
  if (UsesScreening(options, scenario, num)) {
    screened.resize(num);
    Planner::Options first = full;
    first.max_alternations = 1;
    ParallelFor(num, threads, [&](int s) {
      StartResult& r = results[s];
      screened[s] = starts->trees[s].policy;
      if (s > 0 && r.stats.OutOfTime()) return;  // start 0 still gets its value
      const BeliefTree& tree = starts->Tree(s);
      r.value = Alternate(scenario, first, starts->Held(s), tree, &screened[s], &r.stats, &r.rounds,
                          &r.converged, ScopeOf(tree, 0));
      r.converged = true;  // ended by the screening, not by max_alternations
      if (progress) progress->Step(r.value);
    });
    refined = BestDistinct(scenario, *starts, results, options.max_refined_starts, &screened);
    std::vector<char> is_refined(num, 0);
    for (int s : refined) is_refined[s] = 1;
    for (int s = 0; s < num; ++s) {
      if (!is_refined[s]) starts->trees[s].policy = std::move(screened[s]);
    }
    if (progress) progress->Stage("refined starts", static_cast<int>(refined.size()));
  }
  ParallelFor(static_cast<int>(refined.size()), threads, [&](int c) {
    const int s = refined[c];
    StartResult& r = results[s];
    const bool was_screened = !screened.empty();
    if ((s > 0 || was_screened) && r.stats.OutOfTime()) {
      // Start 0 still gets its value: its screened one, or its alternation below.
      if (was_screened) starts->trees[s].policy = std::move(screened[s]);
      return;
    }
    const double screened_value = r.value;
    const BeliefTree& tree = starts->Tree(s);
    r.value = Alternate(scenario, full, starts->Held(s), tree, &starts->trees[s].policy, &r.stats,
                        &r.rounds, &r.converged, ScopeOf(tree, 0));
    // Stopped inside its first round, the full alternation would end below its screened round.
    if (was_screened && !(r.value >= screened_value)) {
      starts->trees[s].policy = std::move(screened[s]);
      r.value = screened_value;
    }
    if (progress) progress->Step(r.value);
  });
  if (!finishes || options.max_finish_search_starts == 0) return results;
  // Each finish-order trial alternates the whole tree, so the search ran in every start cost
  // (starts x decision nodes x robots x destinations) alternations, most of them repeating
  // the search from starts that had converged to the same plan: it runs from the best few
  // distinct plans only. (No start is on the shared tree here: it is only made when nobody can
  // finish early.)
  const std::vector<int> best =
      BestDistinct(scenario, *starts, results, options.max_finish_search_starts);
  if (progress) progress->Stage("finish orders", static_cast<int>(best.size()));
  ParallelFor(static_cast<int>(best.size()), threads, [&](int b) {
    StartResult& r = results[best[b]];
    r.value = SearchFinishOrders(scenario, options, &starts->trees[best[b]], r.value, &r.stats,
                                 &r.rounds);
    if (progress) progress->Step(r.value);
  });
  return results;
}

// The best plan of every distinct set of discrete choices the starts reached, best first, up
// to kMaxChains: what a finer level starts from.
std::vector<PolicyTree> DistinctBest(const Scenario& scenario, const Starts& starts,
                                     const std::vector<StartResult>& results) {
  std::vector<PolicyTree> chains;
  for (int s : BestDistinct(scenario, starts, results, kMaxChains))
    chains.push_back(starts.Copy(s));
  return chains;
}

// The plan's termination and its message: a stop (deadline or token) outranks how the starts
// ended, since the plan is then the best found so far.
void SetTermination(const Planner::Options& options, bool all_converged, const StopCondition& stop,
                    int num_starts, bool screened, Planner::Summary* out) {
  Planner::Summary& summary = *out;
  summary.termination = PlanTerminationOf(
      stop.Check(), all_converged ? PlanTermination::kConverged : PlanTermination::kNoConvergence);
  switch (summary.termination) {
    case PlanTermination::kTimeLimit:
      summary.message = fmt::format(
          "stopped by the time limit (max_seconds = {}, or the caller's deadline): the plan "
          "is the best found so far (drivable, its expected reward exact)",
          options.max_seconds);
      break;
    case PlanTermination::kCancelled:
      summary.message =
          "cancelled through the stop condition's token: the plan is the best found so far "
          "(drivable, its expected reward exact)";
      break;
    case PlanTermination::kConverged:
      summary.message =
          screened
              ? fmt::format(
                    "the best distinct starts (up to {} of {}, ranked by their first alternation "
                    "round) each reached a fixed point of its discrete choices",
                    options.max_refined_starts, num_starts)
              : fmt::format("every one of {} starts reached a fixed point of its discrete choices",
                            num_starts);
      break;
    default:
      summary.message = fmt::format("some start hit max_alternations = {}; best plan kept",
                                    options.max_alternations);
  }
}

// After a stop each start ends its solve and drops the round it was in (Alternate keeps the
// round's start), and the plan is checked and evaluated in full once more (two or three passes
// over the tree). Searching up to the deadline itself put a plan of 10 robots x 2 checkpoints
// (60,053 nodes) with a 2 s limit at 2.13-2.25 s, past the limit's tolerance of
// max(0.05 S, 0.1 s); the search stops this many passes early instead.
constexpr int kTailPasses = 4;
// Below this size a pass takes microseconds: not worth timing.
constexpr int kTimedTreeNodes = 10'000;

// The search's stop: the caller's, with its deadline moved kTailPasses passes over the tree
// earlier (one pass, timed on the first start).
StopCondition SearchStop(const Scenario& scenario, const Starts& starts,
                         const StopCondition& stop) {
  if (!stop.deadline() || starts.Tree(0).num_nodes() < kTimedTreeNodes) return stop;
  const auto begin = Clock::now();
  EvaluatePolicy(scenario, starts.Tree(0), starts.trees[0].policy, EvaluateRequest{});
  const auto pass = Clock::now() - begin;
  return stop.WithDeadline(*stop.deadline() - kTailPasses * pass);
}

// Plans the scenario's decision nodes: the starts, then the subtree search on the best plan.
void Optimise(const Planner::Options& options, const Scenario& scenario, Starts starts,
              const StopCondition& stop, std::vector<PolicyTree>* chains,
              ProgressReporter* progress, Planner::Plan* plan) {
  Planner::Summary& summary = plan->summary;
  const std::vector<StartResult> results = RunStarts(options, scenario, &starts, stop, progress);
  SolveStats stats;
  stats.stop = stop;
  double best = -INFINITY;
  int best_start = 0;
  bool all_converged = true;
  for (std::size_t s = 0; s < results.size(); ++s) {
    stats.solves += results[s].stats.solves;
    stats.iterations += results[s].stats.iterations;
    stats.unconverged += results[s].stats.unconverged;
    summary.num_alternations += results[s].rounds;
    all_converged = all_converged && results[s].converged;
    if (results[s].value > best) {
      best = results[s].value;
      best_start = static_cast<int>(s);
    }
  }
  summary.num_starts = static_cast<int>(results.size());
  if (chains) *chains = DistinctBest(scenario, starts, results);
  // The subtree search is the expensive part: run it once, on the best plan, and only on
  // trees of moderate size.
  PolicyTree best_plan;
  best_plan.policy = std::move(starts.trees[best_start].policy);
  best_plan.tree = starts.on_shared[best_start] ? std::move(*starts.shared)
                                                : std::move(starts.trees[best_start].tree);
  // The bounded search over the lone survivors' choices, once, on the best plan: in every
  // start it would multiply the cost of the starts.
  // (Once stopped it would only evaluate the plan again.)
  if (options.max_lone_search_outcomes > 0 && !stats.OutOfTime()) {
    if (progress) progress->Stage("lone survivors", 1);
    bool converged = false;
    best = Alternate(scenario, options, nullptr, best_plan.tree, &best_plan.policy, &stats,
                     &summary.num_alternations, &converged, ScopeOf(best_plan.tree, 0),
                     /*search_lone=*/true);
    if (progress) progress->Step(best);
  }
  // Two robots have a chain of decision nodes whose choices the enumeration (or the coarse
  // plan) already covers; a restart of a chain's tail would only repeat it.
  if (scenario.num_robots() > 2 &&
      best_plan.tree.num_decision_nodes() <= options.max_subtree_search_nodes) {
    if (progress) progress->Stage("first-level subtrees", 1);
    best = SearchFirstLevelJointly(scenario, options, &best_plan, best, &stats,
                                   &summary.num_alternations);
    if (progress) progress->Step(best);
    SearchSubtrees(scenario, options, &best_plan, best, &stats, &summary.num_alternations,
                   progress);
  }
  plan->tree = std::move(best_plan.tree);
  plan->policy = std::move(best_plan.policy);
  summary.num_continuous_solves = stats.solves;
  summary.num_unconverged_solves = stats.unconverged;
  summary.iterations = stats.iterations;
  SetTermination(options, all_converged, stats.stop, static_cast<int>(results.size()),
                 UsesScreening(options, scenario, static_cast<int>(results.size())), &summary);
}

// Every step of the search keeps the plan drivable; a plan that is not would be a planner bug,
// and its expected reward would not mean anything. The slack is Repair's rounding allowance
// (ReachTolerance) with room to spare, which far from the origin exceeds IsDrivable's
// default.
void CheckDrivable(const Scenario& scenario, const Planner::Plan& plan) {
  double extent = 0.0;
  for (const Robot& robot : scenario.robots)
    extent = std::max(extent, robot.start.cwiseAbs().maxCoeff());
  for (const Destination& d : scenario.destinations)
    extent = std::max(extent, d.position.cwiseAbs().maxCoeff());
  if (std::string why; !IsDrivable(scenario, plan.tree, plan.policy, &why, 1e-9 + 1e-13 * extent)) {
    throw std::logic_error("Planner: internal error, the plan cannot be driven: " +
                           why.substr(0, why.find('\n')));
  }
}

}  // namespace

Planner::Plan SolvePlan(const Planner::Options& requested, const Scenario& scenario,
                        Clock::time_point start_time, const StopCondition& stop,
                        std::vector<PolicyTree>* chains, ProgressReporter* progress) {
  Planner::Options options = requested;
  // Unset: the interior-point solve for teams that can finish early (Options::interior_point
  // says why).
  if (!options.interior_point) {
    options.interior_point = scenario.num_robots() >= 3 && CanFinishBeforeLast(scenario);
  }
  Planner::Plan plan;
  plan.scenario = scenario;
  Planner::Summary& summary = plan.summary;
  summary.options = options;
  Starts starts = MakeStarts(options, scenario, stop, progress);
  summary.tree_seconds = SecondsSince(start_time);
  const auto solve_start = Clock::now();
  if (starts.Tree(0).num_decision_nodes() == 0) {
    PolicyTree only = starts.Copy(0);
    plan.tree = std::move(only.tree);
    plan.policy = std::move(only.policy);
    summary.termination = PlanTermination::kNothingToOptimise;
    summary.message = "no decision node: every route is fixed at time 0";
  } else {
    const StopCondition search = SearchStop(scenario, starts, stop);
    Optimise(options, scenario, std::move(starts), search, chains, progress, &plan);
  }
  CheckDrivable(scenario, plan);
  summary.num_decision_nodes = plan.tree.num_decision_nodes();
  for (int id : plan.tree.decision_nodes())
    summary.num_waypoints += Count(plan.tree.node(id).alive);
  summary.solve_seconds = SecondsSince(solve_start);
  plan.evaluation = Evaluate(scenario, plan.tree, plan.policy);
  summary.expected_reward = plan.evaluation.expected_reward;
  summary.total_seconds = SecondsSince(start_time);
  return plan;
}

}  // namespace internal

namespace {
constexpr internal::EnumNames<PlanTermination, 5> kTerminationTypeNames = {{
    {PlanTermination::kConverged, "converged"},
    {PlanTermination::kNoConvergence, "no_convergence"},
    {PlanTermination::kNothingToOptimise, "nothing_to_optimise"},
    {PlanTermination::kTimeLimit, "time_limit"},
    {PlanTermination::kCancelled, "cancelled"},
}};
static_assert(internal::IsCompleteTable(kTerminationTypeNames));
}  // namespace

PlanTermination PlanTerminationOf(StopCondition::Reason reason, PlanTermination otherwise) {
  switch (reason) {
    case StopCondition::Reason::kDeadline:
      return PlanTermination::kTimeLimit;
    case StopCondition::Reason::kCancelled:
      return PlanTermination::kCancelled;
    case StopCondition::Reason::kNone:
      break;
  }
  return otherwise;
}

std::string_view ToString(PlanTermination type) {
  return internal::NameOf(kTerminationTypeNames, type);
}

PlanTermination ParsePlanTermination(std::string_view text) {
  return internal::ParseName(kTerminationTypeNames, "termination type", text);
}

PlanTermination ParseTerminationType(std::string_view text) {
  return ParsePlanTermination(text);
}  // deprecated alias

bool Planner::Options::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  if (tree.max_nodes < 1)
    return fail(fmt::format("tree.max_nodes = {}: must be >= 1", tree.max_nodes));
  if (tree.max_decision_nodes < 1) {
    return fail(fmt::format("tree.max_decision_nodes = {}: must be >= 1", tree.max_decision_nodes));
  }
  if (max_enumerated_choices < 1) {
    return fail(fmt::format("max_enumerated_choices = {}: must be >= 1", max_enumerated_choices));
  }
  if (max_lone_search_outcomes < 0) {
    return fail(
        fmt::format("max_lone_search_outcomes = {}: must be >= 0", max_lone_search_outcomes));
  }
  if (max_starts < 1) return fail(fmt::format("max_starts = {}: must be >= 1", max_starts));
  if (max_alternations < 1) {
    return fail(fmt::format("max_alternations = {}: must be >= 1", max_alternations));
  }
  if (max_finish_passes < 0) {
    return fail(fmt::format("max_finish_passes = {}: must be >= 0", max_finish_passes));
  }
  if (max_refined_starts < 0) {
    return fail(fmt::format("max_refined_starts = {}: must be >= 0", max_refined_starts));
  }
  if (max_finish_search_starts < 0) {
    return fail(
        fmt::format("max_finish_search_starts = {}: must be >= 0", max_finish_search_starts));
  }
  if (!(max_seconds >= 0.0)) {
    return fail(fmt::format("max_seconds = {}: must be >= 0 (0 = no limit)", max_seconds));
  }
  if (num_threads < 0) {
    return fail(
        fmt::format("num_threads = {}: must be >= 0 (0 = every hardware thread)", num_threads));
  }
  if (max_subtree_passes < 0) {
    return fail(fmt::format("max_subtree_passes = {}: must be >= 0", max_subtree_passes));
  }
  if (max_subtree_starts < 1) {
    return fail(fmt::format("max_subtree_starts = {}: must be >= 1", max_subtree_starts));
  }
  if (max_subtree_search_nodes < 0) {
    return fail(
        fmt::format("max_subtree_search_nodes = {}: must be >= 0", max_subtree_search_nodes));
  }
  if (coarse_to_fine_checkpoints < 1) {
    return fail(
        fmt::format("coarse_to_fine_checkpoints = {}: must be >= 1", coarse_to_fine_checkpoints));
  }
  if (max_lbfgs_iterations < 1) {
    return fail(fmt::format("max_lbfgs_iterations = {}: must be >= 1", max_lbfgs_iterations));
  }
  if (!(function_tolerance >= 0.0)) {
    return fail(fmt::format("function_tolerance = {}: must be >= 0", function_tolerance));
  }
  if (!(gradient_tolerance >= 0.0)) {
    return fail(fmt::format("gradient_tolerance = {}: must be >= 0", gradient_tolerance));
  }
  return true;
}

std::string Planner::Summary::BriefReport() const {
  return fmt::format("hedge: {}, expected reward {:.6f}, {}, {}, {:.3f} s", ToString(termination),
                     expected_reward, Counted(num_decision_nodes, "decision node"),
                     Counted(iterations, "iteration"), total_seconds);
}

std::string Planner::Summary::FullReport() const {
  return fmt::format(
      "Planner summary\n"
      "  termination          {}\n"
      "  message              {}\n"
      "  expected reward      {:.9f}\n"
      "  decision nodes       {}\n"
      "  waypoints            {}\n"
      "  starts               {}\n"
      "  alternations         {}\n"
      "  continuous solves    {} ({} unconverged)\n"
      "  solver iterations    {}\n"
      "  tree seconds         {:.6f}\n"
      "  solve seconds        {:.6f}\n"
      "  total seconds        {:.6f}\n"
      "Options used\n"
      "  max starts           {} (the best {} of them alternated to the end{})\n"
      "  max alternations     {}\n"
      "  enumerated choices   {} (lone search up to {} outcomes)\n"
      "  finish passes        {} (from the best {} starts)\n"
      "  subtree passes       {} ({} starts, trees up to {} decision nodes)\n"
      "  coarse-to-fine above {} checkpoints\n"
      "  max solve seconds    {}{}\n"
      "  threads              {}{}\n"
      "  L-BFGS               {} iterations, function tolerance {}, gradient tolerance {}\n"
      "  interior point       {}\n",
      ToString(termination), message, expected_reward, num_decision_nodes, num_waypoints,
      num_starts, num_alternations, num_continuous_solves, num_unconverged_solves, iterations,
      tree_seconds, solve_seconds, total_seconds, options.max_starts,
      options.max_refined_starts == 0 ? options.max_starts : options.max_refined_starts,
      options.max_refined_starts == 0 ? "" : " with 3+ robots and 2+ checkpoints",
      options.max_alternations, options.max_enumerated_choices, options.max_lone_search_outcomes,
      options.max_finish_passes, options.max_finish_search_starts, options.max_subtree_passes,
      options.max_subtree_starts, options.max_subtree_search_nodes,
      options.coarse_to_fine_checkpoints, options.max_seconds,
      options.max_seconds == 0.0 ? " (no limit)" : "", options.num_threads,
      options.num_threads == 0 ? " (every hardware thread)" : "", options.max_lbfgs_iterations,
      options.function_tolerance, options.gradient_tolerance,
      !options.interior_point   ? "for teams that can finish early"
      : *options.interior_point ? "first, L-BFGS where it does not finish"
                                : "off (L-BFGS only)");
}

Planner::Planner(Options options) : options_(std::move(options)) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("Planner::Options: " + why);
}

Planner::Plan Planner::Solve(const Scenario& scenario, const StopCondition& stop,
                             const ProgressCallback& progress) const {
  internal::ThrowIfInvalid(scenario);
  const auto start_time = internal::Clock::now();
  internal::ProgressReporter reporter(&progress);
  return internal::SolvePlan(options_, scenario, start_time, stop.WithBudget(options_.max_seconds),
                             nullptr, &reporter);
}

}  // namespace hedge
