// Byte keys for memories of decisions: every number a decision reads, bit for bit, so that two
// keys are equal exactly when the inputs are (used by the approximate policy's group-plan and
// decision memories and by the online simulator's decision cache).
#pragma once

#include <cstring>
#include <string>

#include "hedge/mission.h"

namespace hedge::internal {

// Appends x's bytes to key.
inline void AppendBits(std::string& key, double x) {
  char bytes[sizeof(double)];
  std::memcpy(bytes, &x, sizeof x);
  key.append(bytes, sizeof bytes);
}

// Everything MissionPolicy::Next reads from a state: checkpoint, alive robots with their
// positions, finished robots with their destinations, closed destinations (each list counted).
inline std::string MissionStateKey(const MissionState& state) {
  std::string key;
  const auto put = [&](double x) { AppendBits(key, x); };
  put(state.checkpoint);
  put(static_cast<double>(state.alive.size()));
  for (int r : state.alive) put(r), put(state.positions[r].x()), put(state.positions[r].y());
  put(static_cast<double>(state.finished.size()));
  for (const auto& [r, d] : state.finished) put(r), put(d);
  put(static_cast<double>(state.closed.size()));
  for (int d : state.closed) put(d);
  return key;
}

}  // namespace hedge::internal
