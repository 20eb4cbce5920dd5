// Doing: the record is a thread-local string that only an exception passing a scope fills, innermost first.
#include "ppo/doing.h"

#include <exception>
#include <utility>

namespace gridppo::ppo {
namespace {
thread_local std::string failed;
}  // namespace

Doing::Doing(std::string what) : what_(std::move(what)), exceptions_(std::uncaught_exceptions()) {
  // Work starting normally means any earlier failure was handled: it must not name a later one.
  if (exceptions_ == 0) failed.clear();
}

Doing::~Doing() {
  // Unwinding: the innermost scope is the first destroyed, so an outer one never overwrites its name. A move into
  // an empty std::string takes the buffer over and cannot throw.
  if (std::uncaught_exceptions() > exceptions_ && failed.empty()) failed = std::move(what_);
}

std::string Doing::TakeFailed() { return std::exchange(failed, std::string()); }

}  // namespace gridppo::ppo
