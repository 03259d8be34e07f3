// A mission state written as text, the way `hedge next` takes it on its command line
// (docs/cli.md "Running a mission"): --at J, --alive r1,r3 (or -), --finished r2=d1,
// --closed d3, --position r1=X,Y. Parsed against a scenario's names and frame.
#pragma once

#include <string>
#include <vector>

#include "hedge/mission.h"
#include "hedge/scenario.h"

namespace hedge {

// The option texts, already split at commas (CLI11 does that for --alive, --finished and
// --closed; each --position is one ROBOT=X,Y).
struct MissionStateText {
  int at = 0;                          // --at: the checkpoint j, 0 = the start
  std::vector<std::string> alive;      // robot names, or "-" for none; empty: every robot,
                                       // allowed only at --at 0
  std::vector<std::string> finished;   // ROBOT=DESTINATION
  std::vector<std::string> closed;     // destination names
  std::vector<std::string> positions;  // ROBOT=X,Y in the scenario's frame ([lat, lon] when
                                       // geodetic), alive robots only
};

// The state `text` describes in `scenario`. Positions not given are the robots' starts;
// (*given)[r] says whether a position was given for robot r (given may be null). Throws
// ScenarioError with one problem naming the option and its value ("--alive r9: unknown robot
// 'r9', did you mean 'r1'? (...)", "--position r1=a,b: 'a,b' is not X,Y ...", "--at 9: past
// the last checkpoint ..."). Does not check what needs the plan or the policy (positions
// required without a plan: the caller's; the state's own rules: MissionState::IsValid).
MissionState ParseMissionState(const Scenario& scenario, const MissionStateText& text,
                               std::vector<bool>* given = nullptr);

}  // namespace hedge
