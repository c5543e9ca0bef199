// Logging for every stage: levels set by the CLI (-v, -q), messages to stderr, and a progress
// helper that draws a bar on a terminal and prints periodic lines otherwise.
#pragma once

#include <spdlog/spdlog.h>

namespace fdem::log {

enum class Verbosity { Quiet, Normal, Verbose, Debug };

// Sets up the default spdlog logger (stderr, "[fdem] level: message" pattern).
void init(Verbosity v);
bool isTerminal();  // stderr is a terminal

}  // namespace fdem::log
