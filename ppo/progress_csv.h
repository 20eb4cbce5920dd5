// progress.csv as a resume finds it -> the text to keep before the resumed run appends (its header and the rows of
// updates 1..U, U the checkpoint's update) or a refusal naming the line and what is wrong with it.
//
// The rule: the header must be this run's (the logger's columns, in order); then rows 1..U must follow in order,
// each with one cell per column, every cell empty or a number, time/iterations the row's update. Rows after update
// U are dropped (updates the resume redoes, or a row a kill cut short), valid or not. Anything wrong before row U
// is refused, not repaired: those rows are the run's only record of its first U updates, and a resume must not
// quietly lose or reorder them. An empty file, or a header a kill cut short, is rewritten from scratch.
//
// Threading: a pure function.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace gridppo::ppo {

class ProgressCsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One progress.csv line -> its cells, split at every comma: the logger writes no quoted cells. The views point into
// `line`. Also the learning-curve reader's splitter.
std::vector<std::string_view> SplitCsvCells(std::string_view line);

// `name` labels the messages ("RUN/progress.csv line 7: ..."). Throws ProgressCsvError.
std::string ProgressToKeep(std::string_view text, const std::vector<std::string>& columns, std::int64_t update,
                           const std::string& name);

}  // namespace gridppo::ppo
