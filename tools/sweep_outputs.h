// The files a sweep (reproduce, ablate) writes into its --out directory beside the run directories (results.csv,
// results.md, results.json, reproduce.png; ablation.csv, ablation.md) -> each replaced only while what is there is
// what a sweep wrote. The sidecar OUT/.gridppo-outputs lists every such file with a hash of the bytes written; a file
// of one of those names that is not listed, or whose bytes changed since (the user edited it, or put their own file
// there), is the user's, and the sweep refuses before it trains anything, naming the file.
//
//   SweepOutputs outputs(o.out, {"results.csv", "results.md"});
//   outputs.Check();                          // before any run trains
//   ...
//   outputs.Write("results.csv", csv);        // atomic (nn/atomic_file.h), then recorded
//
// Threading: main thread only (the sweep's outputs are written once its runs are done).
#pragma once

#include <string>
#include <vector>

namespace gridppo::tools {

class SweepOutputs {
 public:
  SweepOutputs(std::string dir, std::vector<std::string> names);

  // Throws std::runtime_error naming the first of the names that holds a file no sweep wrote (or one changed since).
  void Check() const;
  // Check for `name`, then the bytes written atomically (a failure throws ppo::CheckpointWriteError naming the file),
  // then recorded in the sidecar.
  void Write(const std::string& name, const std::string& bytes);
  // Records a file of `name` that another writer made (the PNG's): its bytes as they are on disk now.
  void Record(const std::string& name);
  std::string PathOf(const std::string& name) const;

 private:
  void CheckOne(const std::string& name) const;
  void RecordBytes(const std::string& name, const std::string& bytes);

  std::string dir_;
  std::vector<std::string> names_;
};

}  // namespace gridppo::tools
