#include "interrupt.h"

#include <atomic>
#include <csignal>
#include <cstdio>

#include <fmt/format.h>

namespace hedge::cli {
namespace {

// Made before the handler is installed and never destroyed: the handler only reads it.
CancellationToken* token = nullptr;
std::atomic<bool> interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);

// Async-signal-safe: a lock-free store through the token (no allocation, no lock), then the
// default action back for a second Ctrl-C.
extern "C" void OnInterrupt(int) {
  interrupted.store(true, std::memory_order_relaxed);
  if (token) token->Cancel();
  std::signal(SIGINT, SIG_DFL);
}

}  // namespace

CancellationToken InterruptToken() {
  if (!token) {
    token = new CancellationToken();
    std::signal(SIGINT, OnInterrupt);
  }
  return *token;
}

bool Interrupted() { return interrupted.load(std::memory_order_relaxed); }

void ReportStop(const Plan& plan) {
  const Planner::Summary& summary = plan.summary;
  if (summary.termination == PlanTermination::kTimeLimit) {
    fmt::print(
        stderr,
        "hedge: stopped at the {:g} s limit after {:.2f} s; the plan is the best found so far\n",
        summary.options.max_seconds, summary.total_seconds);
  } else if (summary.termination == PlanTermination::kCancelled) {
    fmt::print(stderr, "hedge: interrupted after {:.2f} s; the plan is the best found so far\n",
               summary.total_seconds);
  }
}

Plan SolveInterruptibly(const Planner& planner, const Scenario& scenario,
                        const Planner::ProgressCallback& progress) {
  Plan plan = planner.Solve(scenario, StopCondition().WithToken(InterruptToken()), progress);
  ReportStop(plan);
  return plan;
}

int ExitStatus() { return Interrupted() ? kExitInterrupted : 0; }

}  // namespace hedge::cli
