// A run's state as one list of named tensors: every stateful piece registers once, with how it is written out and
// how it is read back, and SaveCheckpoint / LoadCheckpoint are one loop each over that list.
//
//   StateRegistry reg;
//   reg.AddSpan("rollout.episode_starts", {n_envs}, rollout.episode_starts());        // live storage, both ways
//   reg.AddValues<double>("vecnorm.obs_count", {1}, get, set);                        // state behind accessors
//   reg.Write(path, metadata);   reg.Read(file);
//
// Read is two-phase: every entry is read from the file and checked (dtype, shape, every floating-point value
// finite, the entry's own rule) into a
// staging copy first, and only when all of them passed are the components written, so a bad file never leaves a
// half-restored run. Whole-state rules (AddCheck) run between the two phases. A shape dimension of kAnyLength accepts any length (the episode window).
//
// Data-parallel runs: an entry marked SplitOverRanks holds one equal slice per rank along its first axis (the
// per-env state). WriteGathered collects every rank's slice on rank 0, which writes one file shaped as a single
// process with all the envs would write it; Read with a rank slice takes this rank's part of such a file. Every
// other entry is the same on every rank, and rank 0's is written.
//
// Threading: build, write and read from the thread that owns the components (the learner thread, while idle).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "nn/safetensors.h"
#include "ppo/communicator.h"

namespace gridppo::ppo {

class StateRegistry {
 public:
  static constexpr std::int64_t kAnyLength = -1;

  // Contiguous live storage of exactly product(shape) elements.
  template <typename T>
  void AddSpan(std::string name, std::vector<std::int64_t> shape, std::span<T> live,
               std::function<std::string(const std::vector<T>&)> check = {}) {
    AddValues<T>(
        std::move(name), std::move(shape), [live] { return std::vector<T>(live.begin(), live.end()); },
        [live](const std::vector<T>& v) { std::copy(v.begin(), v.end(), live.begin()); }, std::move(check));
  }
  // State behind accessors. `set` runs only after every entry was read; `check` (optional) rejects a read value
  // with a message before anything is written. A floating-point entry is refused first where any value is NaN or
  // infinite: no state of a run holds one (the run stops or rolls back before it would write it), so a file that
  // does is corrupt whatever its CRC says.
  template <typename T>
  void AddValues(std::string name, std::vector<std::int64_t> shape, std::function<std::vector<T>()> get,
                 std::function<void(const std::vector<T>&)> set,
                 std::function<std::string(const std::vector<T>&)> check = {}) {
    if constexpr (std::is_floating_point_v<T>) {
      check = [own = std::move(check)](const std::vector<T>& v) {
        for (size_t i = 0; i < v.size(); ++i) {
          if (!std::isfinite(v[i])) return "[" + std::to_string(i) + "] = " + std::to_string(v[i]) + " is not finite";
        }
        return own ? own(v) : std::string();
      };
    }
    Entry e;
    e.name = name;
    e.save = [name, shape, get](std::vector<std::vector<unsigned char>>& keep) {
      const std::vector<T> v = get();
      std::vector<std::int64_t> s = shape;
      for (std::int64_t& d : s) d = d == kAnyLength ? static_cast<std::int64_t>(v.size()) : d;
      keep.emplace_back(reinterpret_cast<const unsigned char*>(v.data()),
                        reinterpret_cast<const unsigned char*>(v.data() + v.size()));
      return nn::TensorToWrite{name, nn::DTypeOf<T>(), s, keep.back().data()};
    };
    e.stage = [name, shape, set, check](const nn::SafetensorsFile& f, bool split, int rank,
                                        int ranks) -> std::function<void()> {
      const bool any = !shape.empty() && shape[0] == kAnyLength;
      std::vector<T> v;
      if (split && ranks > 1) {
        std::vector<std::int64_t> whole = shape;
        whole[0] *= ranks;
        const std::vector<T> all = f.Get<T>(name, &whole);
        const size_t part = all.size() / static_cast<size_t>(ranks);
        v.assign(all.begin() + static_cast<std::ptrdiff_t>(part * rank),
                 all.begin() + static_cast<std::ptrdiff_t>(part * (rank + 1)));
      } else {
        v = any ? f.Get<T>(name) : f.Get<T>(name, &shape);
      }
      if (check) {
        if (std::string why = check(v); !why.empty()) {
          throw nn::CheckpointError(f.path() + ": " + name + (why[0] == '[' ? "" : " ") + why);
        }
      }
      return [set, v = std::move(v)] { set(v); };
    };
    entries_.push_back(std::move(e));
  }
  // The entry added last holds one slice per rank along its first axis (see the top of this file).
  void SplitOverRanks() { entries_.back().split = true; }
  // A rule over several entries (the env's columns as one state): runs after every entry was read and checked, before
  // anything is restored; a non-empty answer is the error message ("<path>: <answer>").
  void AddCheck(std::function<std::string()> check) { checks_.push_back(std::move(check)); }

  // The registered names, in registration order (the order tensors are written in).
  std::vector<std::string> Names() const;
  // Writes every entry into one safetensors file (atomically) with the given metadata.
  void Write(const std::string& path, const std::map<std::string, std::string>& metadata) const;
  // A collective: every rank's split entries gathered on rank 0, which writes the file as Write does; the other
  // ranks write nothing.
  void WriteGathered(const std::string& path, const std::map<std::string, std::string>& metadata,
                     Communicator& comm) const;
  // Reads and checks every entry, then restores them all; throws nn::CheckpointError naming the file and tensor.
  // With rank < ranks given, split entries take that rank's slice of a gathered file.
  void Read(const nn::SafetensorsFile& file, int rank = 0, int ranks = 1) const;

 private:
  struct Entry {
    std::string name;
    std::function<nn::TensorToWrite(std::vector<std::vector<unsigned char>>&)> save;
    std::function<std::function<void()>(const nn::SafetensorsFile&, bool split, int rank, int ranks)> stage;
    bool split = false;
  };
  std::vector<Entry> entries_;
  std::vector<std::function<std::string()>> checks_;
};

}  // namespace gridppo::ppo
