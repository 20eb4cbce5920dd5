// GRIDPPO_CHECK(cond): an invariant check that stays on in Release, for the invariants whose failure would corrupt
// data silently (a slab handed to the wrong owner, a policy snapshot past its readers, a payload of the wrong size):
// it prints the condition and its place and aborts. `assert` stays for hot-loop debug checks. The branch is marked
// unlikely and its call is out of line, so a check costs one compare on the hot path (bench env / bench train
// do not move).
//
// It sits in engine/, the lowest floor that every concurrent type (engine's trajectory buffer, ppo's stores and
// pool) can include. Threading: any thread.
#pragma once

namespace gridppo::engine {

[[noreturn]] void CheckFailed(const char* condition, const char* what, const char* file, int line);

}  // namespace gridppo::engine

#define GRIDPPO_CHECK(cond, what)                                                          \
  do {                                                                                     \
    if (__builtin_expect(!(cond), 0)) {                                                    \
      ::gridppo::engine::CheckFailed(#cond, what, __FILE__, __LINE__);                     \
    }                                                                                      \
  } while (0)
