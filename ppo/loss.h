// One PPO minibatch step of SB3 2.3.2's PPO.train(): minibatch + network -> losses/diagnostics, and the gradient
// of the total loss in the network's flat grad vector (clipping and the Adam step are separate learner calls).
//
//   A   = normalize_advantage && B > 1 ? (adv - mean) / (std_unbiased + 1e-8) : adv
//   r   = exp(logp - old_logp)
//   policy_loss  = -mean(min(A r, A clamp(r, 1-c, 1+c)))
//   V'  = clip_range_vf ? old_v + clamp(V - old_v, -cv, cv) : V
//   value_loss   = mean((returns - V')^2)
//   entropy_loss = -mean(H)
//   loss = policy_loss + ent_coef * entropy_loss + vf_coef * value_loss
//   approx_kl = mean((r - 1) - log r),  clip_fraction = mean(|r - 1| > c)
//
// Shards: the minibatch's B columns are split into S = min(shards, B) fixed blocks, shard s holding
// [s*B/S, (s+1)*B/S) (integer division, so sizes differ by at most one). The advantages are normalized over the whole minibatch first;
// then each shard runs forward, loss terms and backward on its own columns with its own network workspace and
// gradient buffer, its terms already scaled by 1/B (the whole-minibatch mean), so the minibatch's gradient is the
// sum of the shard gradients. Compute runs the shards on the worker threads (engine/parallel_for.h) and sums their
// gradients, and their partial sums of the diagnostics, in shard order: the result depends on S, never on the
// thread count. ComputeShard is the unit of work on its own, so a caller can run a subset of the shards (another
// process's share) and sum in the same order.
//
// Branches: with one shard and separate trunks, Compute runs the policy branch (the policy terms) and the value
// branch (the value loss) of the whole minibatch on two threads instead, each into its own tensors of net.grads();
// every number is the one-shard pass's (nn/actor_critic.h, ForwardBranch).
//
// A caller may hand Compute a side task that needs no result of it (the learner's gather of the next minibatch):
// with the branches it runs on the value branch's thread once that branch is done, in the time the policy
// branch's loss terms take longer; with shards, on the learner thread after them.
//
// Threading: a PpoLoss belongs to the learner thread (it owns scratch buffers). Compute uses worker threads inside;
// ComputeShard may run concurrently for different shards between one NormalizeAdvantages and the next.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <span>
#include <vector>

#include "engine/worker_team.h"
#include "nn/actor_critic.h"

namespace gridppo::ppo {

struct PpoLossConfig {
  float clip_range = 0.2f;                // policy ratio clip c
  std::optional<float> clip_range_vf;     // value clip around old values (SB3 default: none)
  float ent_coef = 0.0f;                  // entropy bonus weight
  float vf_coef = 0.5f;                   // value loss weight
  bool normalize_advantage = true;        // per-minibatch advantage normalization
  int shards = 1;                         // fixed column blocks of a minibatch, each its own forward/backward
};

// One minibatch; all spans have B entries, obs is [rows x B] contiguous and must outlive Compute(), in the form the
// net's training passes take (ActorCritic::TrainingObsRows: obs_dim, the live input rows, or bf16 pair words).
struct PpoMinibatch {
  nn::ConstMatrixMap obs{nullptr, 0, 0};
  std::span<const std::int32_t> actions;
  std::span<const float> old_log_prob;
  std::span<const float> old_values;
  std::span<const float> advantages;
  std::span<const float> returns;
};

struct PpoLossStats {
  float policy_loss = 0;
  float value_loss = 0;
  float entropy_loss = 0;
  float loss = 0;
  float approx_kl = 0;
  float clip_fraction = 0;
};

// One shard's partial sums over its columns, combined in shard order into PpoLossStats.
struct PpoShardSums {
  double policy = 0, value = 0, entropy = 0, kl = 0;
  int clipped = 0;
};

// Data-parallel: the whole minibatch a rank's columns belong to (ppo/learner.h gathers its statistics over ranks).
struct WholeMinibatch {
  int batch = 0;        // columns over all ranks
  float adv_mean = 0;   // the advantages' mean and unbiased std over all of them
  float adv_std = 0;
};

class PpoLoss {
 public:
  // Throws std::invalid_argument unless config.shards >= 1.
  explicit PpoLoss(const PpoLossConfig& config, int max_batch = 0);

  // Forward + backward: returns the scalars and leaves dL/dtheta in net.grads() (overwritten). Every shard's
  // buffers are sized on the first call at a batch size (or by Reserve); nothing is allocated after.
  PpoLossStats Compute(nn::ActorCritic& net, const PpoMinibatch& mb);
  // Sizes every shard's workspace and gradient buffer for minibatches of up to max_batch columns.
  void Reserve(const nn::ActorCritic& net, int max_batch);

  // The pieces of Compute, for a caller that runs only some of the shards. Learner thread, in this order:
  // NormalizeAdvantages(mb); then ComputeShard(s, ...) for each shard (any threads); then Combine.
  // Shards of the minibatch given to the last NormalizeAdvantages: min(config.shards, B).
  int active_shards() const { return active_; }
  // Columns [begin, end) of shard s in a minibatch of `batch`.
  static std::pair<int, int> ShardColumns(int batch, int shards, int s);
  void NormalizeAdvantages(const PpoMinibatch& mb);
  // Shard s's gradient (of the whole-minibatch loss, restricted to its columns) into `grads` (num_params floats,
  // overwritten; aligned as an nn::Vector's storage, see Shard) and its partial sums. packed: net.PackParams() of the parameters being differentiated.
  PpoShardSums ComputeShard(const nn::ActorCritic& net, nn::PackedParams packed, const PpoMinibatch& mb, int s,
                            std::span<float> grads);
  // Each shard's gradient buffer (num_params floats, after Reserve).
  std::span<float> shard_grads(int s) {
    nn::Vector& g = shards_[static_cast<std::size_t>(s)].grads;
    return {g.data(), static_cast<std::size_t>(g.size())};
  }
  // The statistics from the shards' sums, added in shard order.
  PpoLossStats Combine(std::span<const PpoShardSums> sums) const;
  // The same over a whole minibatch of `batch` columns (data-parallel: the sums already added over ranks).
  PpoLossStats Combine(std::span<const PpoShardSums> sums, int batch) const;

  // Data-parallel: this rank's columns `mb` (possibly none) of `whole`. The advantages are normalized with the whole
  // minibatch's mean and std and every term is scaled by 1 / whole.batch, so the ranks' gradients (left in
  // net.grads()) and the returned sums add up over the ranks to the whole minibatch's. Shards split this rank's
  // columns as in Compute.
  PpoShardSums ComputePart(nn::ActorCritic& net, const PpoMinibatch& mb, const WholeMinibatch& whole);

  // As Compute, on `packed`: a current PackParams of net's parameters (a learner that packs in its optimizer step,
  // with ForEachParamRange and PackRange).
  PpoLossStats Compute(nn::ActorCritic& net, const PpoMinibatch& mb, nn::PackedParams packed);
  // And runs `side` (see the top) before it returns; side must not touch mb, net or this loss.
  PpoLossStats Compute(nn::ActorCritic& net, const PpoMinibatch& mb, nn::PackedParams packed,
                       const std::function<void()>& side);

  // f(range, begin, end) over net's parameters, run on the loss's threads: for the passes over the parameters
  // around a minibatch step (the shard gradients' sum, the Adam step with the clip factor, the packing), which go
  // element by element or layer by layer, so their bits do not depend on the cut. With branches (one shard, two
  // trunks), range 0 is the policy branch's layers and range 1 the value branch's, one call per layer, each on
  // the thread that computed that branch; with shards, one range per active shard, cut at the layer starts nearest
  // to equal shares (ActorCritic::LayerCut). Learner thread, between minibatch steps.
  template <typename F>
  void ForEachParamRange(const nn::ActorCritic& net, F&& f) {
    if (branches_) {
      engine::RunOnTeam(team_, 2, [&](int r) {
        net.ForEachBranchLayer(BranchOf(r), [&](std::size_t begin, std::size_t end) { f(r, begin, end); });
      });
      return;
    }
    const int ranges = active_;
    cuts_[0] = 0;
    for (int r = 1; r < ranges; ++r) {
      cuts_[static_cast<std::size_t>(r)] = net.LayerCut(static_cast<std::size_t>(r) * net.num_params() / ranges);
    }
    cuts_[static_cast<std::size_t>(ranges)] = net.num_params();
    engine::RunOnTeam(team_, ranges, [&](int r) {
      f(r, cuts_[static_cast<std::size_t>(r)], cuts_[static_cast<std::size_t>(r) + 1]);
    });
  }
  // The L2 norm of the last Compute's gradient, ActorCritic::GradNorm's bits: each tensor's sum of squares is taken
  // on the thread that wrote it (a branch after its backward, a range in the shard sum).
  float grad_norm() const;
  // The same norm of net.grads() as it is now (data-parallel: after the gradient's allreduce), in the loss's buffer.
  float GradNormNow(const nn::ActorCritic& net);
  // Whether the last Compute ran the net's two branches (one shard and separate trunks) rather than shards.
  bool ran_branches() const { return branches_; }

  // Per-sample values of the last Compute (for tests and diagnostics).
  std::span<const float> log_prob() const { return {log_prob_.data(), batch_}; }
  std::span<const float> entropy() const { return {entropy_.data(), batch_}; }
  std::span<const float> ratio() const { return {ratio_.data(), batch_}; }
  std::span<const float> advantages() const { return {adv_.data(), batch_}; }  // after normalization
  float advantages_mean() const { return adv_mean_; }
  float advantages_std() const { return adv_std_; }

 private:
  // Range or thread r of the branch passes: 0 the policy branch (on the calling thread), 1 the value branch.
  static nn::ActorCritic::Branch BranchOf(int r) {
    return r == 0 ? nn::ActorCritic::Branch::kPolicy : nn::ActorCritic::Branch::kValue;
  }
  void ReserveColumns(int batch, int n_actions);
  // Every active shard of `mb` on the workers, their gradients added in shard order into net.grads() and their sums
  // into sums_ (after Prepare).
  void RunShards(nn::ActorCritic& net, const PpoMinibatch& mb, nn::PackedParams packed,
                 const std::function<void()>* side = nullptr);
  // Compute's body, with the side task or none.
  PpoLossStats ComputeWith(nn::ActorCritic& net, const PpoMinibatch& mb, nn::PackedParams packed,
                           const std::function<void()>* side);
  // One shard and separate trunks: the policy branch (its loss terms: policy, entropy, KL, clipping) and the value
  // branch (the value loss) on two threads, straight into net.grads(), each into its own tensors. Every number is
  // the one-shard pass's, so results do not change with the thread count or with this path.
  void RunBranches(nn::ActorCritic& net, const PpoMinibatch& mb, nn::PackedParams packed,
                   const std::function<void()>* side);
  PpoShardSums PolicyTerms(const PpoMinibatch& mb, const nn::ConstMatrixRef& logits, int begin, int n);
  PpoShardSums ValueTerms(const PpoMinibatch& mb, const nn::ConstMatrixRef& values, int begin, int n);
  // The sums of squares of branch's tensors in `grads`, into tensor_sum_sq_.
  void BranchSumSquares(const nn::ActorCritic& net, nn::ActorCritic::Branch branch, std::span<const float> grads);
  PpoShardSums ComputeBranch(const nn::ActorCritic& net, nn::PackedParams packed, const PpoMinibatch& mb,
                             nn::ActorCritic::Branch branch, std::span<float> grads);
  // Shard sums added in order.
  static PpoShardSums Total(std::span<const PpoShardSums> sums);
  // Sets the batch, the shards and the normalized advantages; mean/std given (data-parallel) or computed here.
  void Prepare(const PpoMinibatch& mb, int scale_batch, const WholeMinibatch* whole);

  // One shard's own network workspace and gradient buffer. The buffer is an Eigen vector, aligned like the
  // network's own grads: Eigen's products pick their code path, so their rounding, by the alignment of what they
  // write, and a std::vector's address would make the bits depend on the allocator.
  struct Shard {
    nn::TrainingWorkspace ws;
    nn::Vector grads;
  };

  PpoLossConfig config_;
  std::vector<Shard> shards_;
  std::vector<PpoShardSums> sums_;  // [shards], Compute's copy of every shard's sums in shard order
  std::size_t batch_ = 0;
  int scale_batch_ = 0;  // the columns every mean is over: batch_, or the whole minibatch's over ranks
  int active_ = 1;
  // The shards' threads: one fork-join per minibatch step, thousands per second, so a team that stays awake
  // between them (engine/worker_team.h) rather than a oneTBB fork and join each time.
  std::unique_ptr<engine::WorkerTeam> team_;
  std::vector<std::size_t> cuts_;       // [shards + 1], ForEachParamRange's range edges
  std::vector<double> tensor_sum_sq_;   // [tensors], the last gradient's sum of squares per tensor
  bool branches_ = false;               // the last Compute ran RunBranches
  nn::TrainingWorkspace value_ws_;      // the value branch's (the policy branch uses shard 0's)
  std::vector<float> log_prob_, entropy_, ratio_, adv_, c_logp_, c_entropy_;
  nn::Matrix logp_, probs_, dlogits_, dvalues_;  // probs_: softmax of each column, shared by entropy and backward
  float adv_mean_ = 0, adv_std_ = 0;
};

}  // namespace gridppo::ppo
