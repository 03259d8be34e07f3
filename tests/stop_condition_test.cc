#include "hedge/stop_condition.h"

#include <chrono>
#include <limits>
#include <thread>

#include <doctest/doctest.h>

TEST_CASE("StopCondition: the default never stops") {
  const hedge::StopCondition never;
  CHECK_FALSE(never.ShouldStop());
  CHECK(never.SecondsLeft() == std::numeric_limits<double>::infinity());
  CHECK(hedge::StopCondition::AfterSeconds(0).Check() == hedge::StopCondition::Reason::kNone);
}

TEST_CASE("StopCondition: a deadline in the past stops, the earlier deadline wins") {
  const auto now = hedge::StopCondition::Clock::now();
  const hedge::StopCondition late =
      hedge::StopCondition().WithDeadline(now + std::chrono::hours(1));
  CHECK_FALSE(late.ShouldStop());
  const hedge::StopCondition early = late.WithDeadline(now - std::chrono::seconds(1));
  CHECK(early.Check() == hedge::StopCondition::Reason::kDeadline);
  // Adding a later deadline keeps the earlier one.
  CHECK(early.WithDeadline(now + std::chrono::hours(2)).ShouldStop());
  CHECK(early.SecondsLeft() < 0);
}

TEST_CASE("StopCondition: a short budget runs out") {
  const hedge::StopCondition soon = hedge::StopCondition::AfterSeconds(0.01);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  CHECK(soon.Check() == hedge::StopCondition::Reason::kDeadline);
}

TEST_CASE("StopCondition: copies share the cancellation token") {
  const hedge::CancellationToken token;
  const hedge::StopCondition a = hedge::StopCondition::AfterSeconds(3600).WithToken(token);
  const hedge::StopCondition b = a;  // as passed down to a worker
  CHECK_FALSE(b.ShouldStop());
  std::thread([token] { token.Cancel(); }).join();
  CHECK(a.Check() == hedge::StopCondition::Reason::kCancelled);
  CHECK(b.Check() == hedge::StopCondition::Reason::kCancelled);
}

TEST_CASE("StopCondition: a negative or NaN budget is refused, naming it") {
  CHECK_THROWS_WITH(hedge::StopCondition::AfterSeconds(-1),
                    doctest::Contains("budget = -1 s must be >= 0"));
  CHECK_THROWS_AS(hedge::StopCondition::AfterSeconds(std::numeric_limits<double>::quiet_NaN()),
                  std::invalid_argument);
}
