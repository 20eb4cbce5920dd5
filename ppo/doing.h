// What the process was doing when it failed, for the messages that carry no context of their own (std::bad_alloc
// says only "std::bad_alloc"): a scope names its work when it opens ("reading trace file 'big.jsonl'") -> an
// exception leaving the scope keeps the innermost such name -> the front-end prints "out of memory reading trace
// file 'big.jsonl'". The name is built when the scope opens, while there is memory, and moved (never copied) when an
// exception passes, so recording the failure allocates nothing.
//
// Threading: each thread has its own record; a scope is opened and closed on one thread.
#pragma once

#include <string>

namespace gridppo::ppo {

class Doing {
 public:
  explicit Doing(std::string what);
  ~Doing();
  Doing(const Doing&) = delete;
  Doing& operator=(const Doing&) = delete;

  // The innermost scope an exception left on this thread since the last call ("" when none); clears the record.
  static std::string TakeFailed();

 private:
  std::string what_;
  int exceptions_;  // std::uncaught_exceptions() when the scope opened
};

}  // namespace gridppo::ppo
