#include "cli_common.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>
#include <unistd.h>

namespace hedge::cli {

int Guarded(const std::string& file, const std::function<int()>& body) {
  const std::string shown = file == kStandardInput ? std::string(kStandardInputName) : file;
  // Every message names the input, once: the loaders name it already in some.
  const auto print = [&](std::string_view problem) {
    const bool named = !shown.empty() && problem.starts_with(shown + ":");
    if (named || shown.empty()) {
      fmt::print(stderr, "error: {}\n", problem);
    } else {
      fmt::print(stderr, "error: {}: {}\n", shown, problem);
    }
  };
  try {
    return body();
  } catch (const ScenarioError& e) {
    for (const std::string& problem : e.problems()) print(problem);
  } catch (const PlanFileError& e) {
    // Names the plan file itself.
    fmt::print(stderr, "error: {}\n", e.what());
  } catch (const std::exception& e) {
    print(e.what());
  }
  return kExitInvalidScenario;
}

int MissingScenario(std::string_view command) {
  fmt::print(stderr, "error: hedge {}: give a scenario FILE or --plan PLAN.json (one of them)\n"
                     "Run with --help for more information.\n",
             command);
  return kExitUsage;
}

std::string RobotNames(const Scenario& scenario, RobotSet set) {
  std::string names;
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (!Contains(set, i)) continue;
    if (!names.empty()) names += ' ';
    names += scenario.robots[i].name;
  }
  return names.empty() ? "-" : names;
}

void PrintJson(const nlohmann::json& json) {
  std::cout << std::setw(2) << json << '\n';
  FlushStandardOutput();
}

void FlushStandardOutput() {
  std::cout.flush();
  if (!std::cout || std::fflush(stdout) != 0) {
    throw std::runtime_error(fmt::format("cannot write standard output: {}", std::strerror(errno)));
  }
}

CLI::Validator WholeNumber() {
  return CLI::Validator(
      [](std::string& text) {
        char* end = nullptr;
        errno = 0;
        const double value = std::strtod(text.c_str(), &end);
        // 2^63: beyond it no integer option can hold the value anyway.
        const bool whole = !text.empty() && end == text.c_str() + text.size() && errno == 0 &&
                           std::isfinite(value) && value == std::floor(value) &&
                           std::abs(value) < 9.2e18;
        if (whole) text = fmt::format("{:.0f}", value);
        return std::string();
      },
      "", "WHOLE_NUMBER");
}

ProgressBar::ProgressBar(std::string label, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), enabled_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() {
  if (drawn_) fmt::print(stderr, "\r\033[K");
}

double ProgressBar::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressBar::Draw(double fraction, std::string_view detail) {
  if (!enabled_ || ElapsedSeconds() < 1.0) return;
  constexpr int kWidth = 30;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const int filled = static_cast<int>(fraction * kWidth);
  fmt::print(stderr, "\r{} [{}{}] {:3.0f}%  {}\033[K", label_, std::string(filled, '#'),
             std::string(kWidth - filled, '.'), 100.0 * fraction, detail);
  std::fflush(stderr);
  drawn_ = true;
}

std::function<bool(std::int64_t, std::int64_t)> ProgressBar::Callback() {
  if (!enabled_) return {};
  return [this](std::int64_t done, std::int64_t total) {
    const double fraction = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 0.0;
    Draw(fraction, fmt::format("{}/{} {}", done, total, unit_));
    return true;
  };
}

ElapsedProgress::ElapsedProgress(std::string label, double budget_seconds)
    : bar_(std::move(label), ""), budget_seconds_(budget_seconds) {
  if (!bar_.enabled()) return;
  thread_ = std::thread([this] {
    std::unique_lock lock(mutex_);
    while (!stop_.wait_for(lock, std::chrono::milliseconds(200), [this] { return stopping_; })) {
      const double elapsed = bar_.ElapsedSeconds();
      if (budget_seconds_ > 0) {
        bar_.Draw(elapsed / budget_seconds_,
                  fmt::format("{:.1f} s of at most {:g} s", elapsed, budget_seconds_));
      } else {
        bar_.Draw(0.0, fmt::format("{:.1f} s", elapsed));
      }
    }
  });
}

ElapsedProgress::~ElapsedProgress() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  stop_.notify_one();
  thread_.join();
}

}  // namespace hedge::cli
