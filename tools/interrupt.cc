#include "interrupt.h"

#include <atomic>
#include <csignal>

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

StopCondition InterruptStop(double seconds) {
  return StopCondition().WithToken(InterruptToken()).WithBudget(seconds);
}

bool Interrupted() { return interrupted.load(std::memory_order_relaxed); }

int ExitStatus() { return Interrupted() ? kExitInterrupted : 0; }

}  // namespace hedge::cli
