// The default spdlog logger of every stage: stderr, "[fdem] level: message".
#include "fdem/common/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <unistd.h>

#include <memory>

namespace fdem::log {
namespace {

spdlog::level::level_enum levelOf(Verbosity v) {
  switch (v) {
    case Verbosity::Quiet:
      return spdlog::level::warn;
    case Verbosity::Normal:
      return spdlog::level::info;
    case Verbosity::Verbose:
      return spdlog::level::debug;
    case Verbosity::Debug:
      return spdlog::level::trace;
  }
  return spdlog::level::info;
}

}  // namespace

void init(Verbosity v) {
  // The colour sink colours the level only when stderr is a terminal.
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>("fdem", std::move(sink));
  logger->set_pattern("[fdem] %^%l%$: %v");
  logger->set_level(levelOf(v));
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(std::move(logger));
}

bool isTerminal() {
  return ::isatty(STDERR_FILENO) == 1;
}

}  // namespace fdem::log
