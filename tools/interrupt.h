// Ctrl-C for the commands that plan (plan, schedule, sweep, simulate, compare, render): the
// first SIGINT cancels a token the command's StopCondition carries, so the search stops within
// a fraction of a second and the command prints the best result so far and exits
// kExitInterrupted; a second SIGINT kills the process as usual.
#pragma once

#include "hedge/stop_condition.h"

namespace hedge::cli {

// 128 + SIGINT, what a shell reports for a process ended by Ctrl-C.
constexpr int kExitInterrupted = 130;

// Installs the SIGINT handler (once) and returns the token it cancels.
CancellationToken InterruptToken();

// Ctrl-C's stop condition (the token above), also stopping `seconds` from now (0: no limit):
// what every long call of a command is given.
StopCondition InterruptStop(double seconds = 0.0);

// True once SIGINT has arrived.
bool Interrupted();

// kExitInterrupted once SIGINT has arrived, else 0: a command's status after it printed what it
// had.
int ExitStatus();

}  // namespace hedge::cli
