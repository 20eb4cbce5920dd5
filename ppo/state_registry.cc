// StateRegistry: one loop to write, one two-phase loop to read.
#include "ppo/state_registry.h"

namespace gridppo::ppo {

std::vector<std::string> StateRegistry::Names() const {
  std::vector<std::string> names;
  for (const Entry& e : entries_) names.push_back(e.name);
  return names;
}

void StateRegistry::Write(const std::string& path, const std::map<std::string, std::string>& metadata) const {
  std::vector<std::vector<unsigned char>> keep;
  keep.reserve(entries_.size());  // the tensors point into these buffers: no reallocation while they are made
  std::vector<nn::TensorToWrite> tensors;
  for (const Entry& e : entries_) tensors.push_back(e.save(keep));
  nn::WriteSafetensors(path, tensors, metadata);
}

void StateRegistry::WriteGathered(const std::string& path, const std::map<std::string, std::string>& metadata,
                                  Communicator& comm) const {
  std::vector<std::vector<unsigned char>> keep;
  keep.reserve(2 * entries_.size());
  std::vector<nn::TensorToWrite> tensors;
  for (const Entry& e : entries_) {
    nn::TensorToWrite t = e.save(keep);
    if (e.split) {
      std::vector<unsigned char> all;
      comm.GatherToRoot(keep.back(), all);
      keep.push_back(std::move(all));
      t.data = keep.back().data();
      t.shape[0] *= comm.size();
    }
    tensors.push_back(std::move(t));
  }
  if (comm.root()) nn::WriteSafetensors(path, tensors, metadata);
}

void StateRegistry::Read(const nn::SafetensorsFile& file, int rank, int ranks) const {
  std::vector<std::function<void()>> commits;
  for (const Entry& e : entries_) commits.push_back(e.stage(file, e.split, rank, ranks));
  for (const auto& check : checks_) {
    if (std::string why = check(); !why.empty()) throw nn::CheckpointError(file.path() + ": " + why);
  }
  for (const auto& commit : commits) commit();
}

}  // namespace gridppo::ppo
