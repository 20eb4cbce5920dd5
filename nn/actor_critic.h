// SB3 ActorCriticPolicy (MlpPolicy) in float32: obs [obs_dim x B] -> pi trunk -> action_net -> logits [A x B]
//                                                                  -> vf trunk -> value_net  -> values [1 x B]
//
// All parameters sit in ONE flat float vector (grads in another of the same layout), tensor by tensor in SB3's
// policy.parameters() order, each tensor in PyTorch's row-major [out, in] layout:
//   separate trunks (default):
//     mlp_extractor.policy_net.{0,2,4,..}.weight [w_i, w_{i-1}], .bias [w_i]   (Sequential index 2*i: Linear, act)
//     mlp_extractor.value_net.{0,2,..}.weight / .bias
//     action_net.weight [n_actions, last_pi], action_net.bias [n_actions]
//     value_net.weight [1, last_vf], value_net.bias [1]
//   shared_trunk = true: mlp_extractor.shared_net.{0,2,..}.weight/.bias built from pi_widths (vf_widths is
//     unused), then action_net.* and value_net.* both read the shared latent.
// So Adam, clipping and checkpoints work on one contiguous span, and a vector is byte-for-byte torch's
// parameters_to_vector(policy.parameters()).
//
// Products in float32, or with bf16 inputs and float32 sums when config.precision says so (precision.h).
// Forward products read a second, packed copy of the weights (W transposed, dense_forward.h; in bf16 dense_bf16.h's
// pairs), made by Pack() once per parameter version: Forward packs the live parameters itself; Infer takes a
// PackedParams made by the caller (the learner packs once per published policy, so actors never repack).
//
// Training can also run sharded: the learner packs once (PackParams), then any number of threads each run the const
// Forward/Backward on their own columns with their own TrainingWorkspace and gradient buffer (ppo/loss.h sums the
// buffers in a fixed order). A column's numbers do not depend on the shard it is in, so only that sum's order moves
// the result.
//
// Threading: the member-workspace Forward/Backward, PackParams and the parameter/grad accessors are for the one
// learner thread. Pack(), Infer() and the TrainingWorkspace Forward/Backward are const and may be called
// concurrently from any number of threads, each with its own workspace (and gradient buffer), on parameters and a
// packed snapshot nobody writes while they run.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "nn/activation.h"
#include "nn/dense_bf16.h"
#include "nn/init.h"
#include "nn/input_rows.h"
#include "nn/mlp.h"
#include "nn/precision.h"
#include "nn/types.h"

namespace gridppo::nn {

struct ActorCriticConfig {
  int obs_dim = 147;                 // width of one flattened observation (7x7x3 Minigrid image here)
  int n_actions = 7;                 // categorical action count
  std::vector<int> pi_widths{64, 64};  // hidden widths of the policy trunk (or of the shared trunk)
  std::vector<int> vf_widths{64, 64};  // hidden widths of the value trunk (ignored when shared_trunk)
  Activation activation = Activation::kTanh;
  bool shared_trunk = false;         // one trunk feeding both heads
  Init init = Init::kOrthogonal;     // kOrthogonal = SB3 ortho_init (gains sqrt 2 / 0.01 / 1, zero biases)
  Precision precision = Precision::kFloat32;  // the products' arithmetic (precision.h); the packed layout follows it
};

// Throws std::invalid_argument naming the field, e.g. `nn.obs_dim must be > 0 (got 0)`, or the precision this CPU
// cannot run (CheckPrecisionSupported).
void Validate(const ActorCriticConfig& config);
// Compact JSON (stored in checkpoints' __metadata__.config) and back; parse errors throw std::invalid_argument.
// A JSON without "precision" (written before it existed) reads as float32.
std::string ToJson(const ActorCriticConfig& config);
ActorCriticConfig ActorCriticConfigFromJson(const std::string& json);

// A network's weights in the forward layout: every layer's PackDense block, in parameter order
// (ActorCritic::packed_size() floats, made by ActorCritic::Pack). A typed pointer, so that a flat SB3-layout
// parameter vector cannot be passed where the packed one is expected.
struct PackedParams {
  const float* data = nullptr;
};

// Name, PyTorch shape and place of one tensor in the flat vector.
struct TensorSlot {
  std::string name;
  std::vector<std::int64_t> shape;
  std::size_t offset = 0;
  std::size_t size = 0;
};

// Per-thread buffers for Infer (and, inside ActorCritic, for Forward). Sized by Reserve; no allocation after.
struct InferenceWorkspace {
  MlpWorkspace pi, vf;
  Matrix logits, values;
  int capacity = 0;
};

// Buffers of one training pass (Forward, then Backward) over a block of columns: the activations Backward reads and
// its scratch. One per thread or shard; sized by ActorCritic::ReserveTraining, no allocation after.
struct TrainingWorkspace {
  InferenceWorkspace fwd;
  Matrix dpi, dvf;                   // dL/d(latent) of each trunk
  const float* obs_data = nullptr;   // the obs of the last Forward (the caller keeps it alive until Backward)
  Eigen::Index obs_rows = 0;         // its rows: obs_dim, or the live rows' count (ActorCritic::SetInputRows)
  Eigen::Index obs_stride = 0;       // its outer stride (a column block of a bigger matrix is allowed)
  int batch = 0;
  auto logits() const { return fwd.logits.leftCols(batch); }  // [n_actions x B]
  auto values() const { return fwd.values.leftCols(batch); }  // [1 x B]
};

// Infer runs big batches in chunks of at most this many columns, which bounds its workspace. Every forward product
// is a DenseForward (dense_forward.h), whose result for a column does not depend on the batch around it: a
// sample's logits and value are bitwise the same whatever the batch it arrives in, in Infer or in Forward. That
// keeps rollouts bit-identical across actor thread counts and env block sizes, and makes the update's first
// minibatch see ratio == 1 exactly.
inline constexpr int kInferChunk = 256;

class ActorCritic {
 public:
  // Deterministic: the same (config, seed) gives bit-identical parameters.
  ActorCritic(const ActorCriticConfig& config, std::uint64_t init_seed);

  const ActorCriticConfig& config() const { return config_; }
  std::size_t num_params() const { return num_params_; }
  const std::vector<TensorSlot>& tensors() const { return tensors_; }
  const TensorSlot& tensor(const std::string& name) const;  // throws std::invalid_argument if unknown

  std::span<float> params() { return {params_.data(), num_params_}; }
  std::span<const float> params() const { return {params_.data(), num_params_}; }
  std::span<float> grads() { return {grads_.data(), num_params_}; }
  std::span<const float> grads() const { return {grads_.data(), num_params_}; }
  // A tensor's values as PyTorch's row-major [out, in] == column-major [in, out] (W^T) map.
  MatrixMap ParamMap(const std::string& name);

  // Floats in the packed layout, and params (num_params() floats, flat layout) -> packed (packed_size() floats).
  std::size_t packed_size() const { return packed_size_; }
  void Pack(const float* params, float* packed) const;
  // Pack in pieces, for a learner that updates the parameters by ranges on several threads and packs each range on
  // the thread that updated it: PackRange packs the layers whose weights start in [begin, end) into `packed`, from
  // the live parameters, so ranges cut at layer starts pack every layer once. LayerCut(offset) is the layer start
  // (or num_params()) nearest to `offset`, the lower one on a tie. Any thread, on disjoint ranges.
  std::size_t LayerCut(std::size_t offset) const;
  void PackRange(float* packed, std::size_t begin, std::size_t end) const;
  float* packed_buffer() { return packed_.data(); }

  // --- Training path (learner thread) ---
  // Grows the training workspaces to max_batch columns (Forward calls it too; call it up front to keep the first
  // minibatch allocation-free).
  void Reserve(int max_batch);
  // Caches activations for Backward. obs is referenced, not copied: keep it alive and unchanged until Backward.
  void Forward(const ConstMatrixRef& obs);
  int batch() const { return ws_.batch; }
  auto logits() const { return ws_.logits(); }   // [n_actions x B]
  auto values() const { return ws_.values(); }   // [1 x B]
  ConstMatrixRef value_latent() const;           // phi(s) [last vf width x B]
  ConstMatrixRef policy_latent() const;          // [last pi width x B]
  // dlogits [n_actions x B], dvalues [1 x B]: gradients of the (already batch-averaged) loss w.r.t. the outputs
  // of the last Forward. Overwrites grads() (zero_grad + backward). dlogits/dvalues are not modified.
  void Backward(const ConstMatrixRef& dlogits, const ConstMatrixRef& dvalues);

  // --- Skipping input rows that are zero (input_rows.h) ---
  // Whether the training passes can skip rows: float32 products, and trunks with layers (the rows are the first
  // layers' depth). bf16 sums two features per instruction, so dropping one would regroup the pairs and move bits.
  bool CanSkipInputRows() const;
  // Learner thread, between passes. With rows set (CanSkipInputRows, rows->dim() == obs_dim), PackParams and
  // PackRange compact the first layers' packed blocks to rows->rows(), and every training Forward / Backward
  // (member, sharded and branch) takes obs holding those rows only (InputRows::Select of each column): the same
  // numbers as the full obs on the full blocks when every skipped row is zero in those obs, bit for bit where
  // nn::kInputRowsExact. Pack and Infer are untouched (snapshots for actors and evaluation keep every row). null:
  // every row again; the packed buffer stays compacted until the next PackParams. The caller keeps *rows alive
  // and unchanged while it is set.
  void SetInputRows(const InputRows* rows);
  const InputRows* input_rows() const { return input_rows_; }

  // --- Training obs already in bf16 pair words (dense_bf16.h) ---
  // Whether the training passes can take them: bf16 products, and trunks with layers (the first layers read them).
  bool CanPairObs() const;
  // Learner thread, between passes. On (CanPairObs), every training Forward / Backward (member, sharded and branch)
  // takes obs as pair words, PairedRows(obs_dim) per column (ConvertToPairWords of each column, made once per
  // update): the same numbers, bit for bit, as the float obs they came from, without converting them again in each
  // pass. Pack and Infer are untouched.
  void SetPairedObs(bool on);
  bool paired_obs() const { return training_form_ == InputForm::kBf16Pairs; }
  // The floats per obs column a training pass takes, in the form set above: obs_dim, the input rows' count, or the
  // pair words'.
  int TrainingObsRows() const {
    if (paired_obs()) return PairedRows(config_.obs_dim);
    return input_rows_ != nullptr ? input_rows_->count() : config_.obs_dim;
  }

  // --- Sharded training path ---
  // Learner thread: packs the live parameters for the const Forward below (once per parameter version).
  PackedParams PackParams();
  // The same buffer without packing: for a caller that has just packed it whole with PackRange.
  PackedParams PackedCurrent() const { return {packed_.data()}; }
  // Any thread, own workspace: as Forward/Backward above, on `packed` (PackParams of the live parameters, which
  // must not change until Backward) and into `grads` (num_params() floats, overwritten).
  void ReserveTraining(TrainingWorkspace& ws, int max_batch) const;
  void Forward(PackedParams packed, const ConstMatrixRef& obs, TrainingWorkspace& ws) const;
  void Backward(TrainingWorkspace& ws, const ConstMatrixRef& dlogits, const ConstMatrixRef& dvalues,
                std::span<float> grads) const;

  // The gradient norm the learner clips with: each tensor's sum of squares (nn::SumSquares, in double), added in
  // tensor order, the root rounded to float; torch's clip_grad_norm_ is likewise the norm of the per-tensor norms.
  // Per tensor, so threads that each hold some tensors can compute their sums apart: TensorSumSquares fills
  // sums[t] for the tensors inside [begin, end) (a range cut at layer starts holds whole tensors), and
  // nn::NormOfSums(sums) then gives GradNorm's bits. Any thread, on disjoint ranges. GradNorm itself allocates
  // its sums: for tests and one-off use, not per minibatch.
  float GradNorm(std::span<const float> grads) const;
  void TensorSumSquares(std::span<const float> grads, std::size_t begin, std::size_t end,
                        std::span<double> sums) const;

  // --- The two branches, for a net with separate trunks (config().shared_trunk false) ---
  // The policy branch is the policy trunk with the action head (-> logits), the value branch the value trunk with
  // the value head (-> values). They share nothing but the obs, so a learner may run them on two threads, each with
  // its own TrainingWorkspace, into disjoint parts of one gradient vector: every number is the whole
  // Forward/Backward's, bit for bit. ForwardBranch fills only its own output of ws (logits() or values());
  // BackwardBranch takes dL/dlogits or dL/dvalues and writes only the branch's tensors of `grads`.
  enum class Branch { kPolicy, kValue };
  void ForwardBranch(Branch b, PackedParams packed, const ConstMatrixRef& obs, TrainingWorkspace& ws) const;
  void BackwardBranch(Branch b, TrainingWorkspace& ws, const ConstMatrixRef& d_out, std::span<float> grads) const;
  // f(begin, end) for each layer of branch b, in parameter order: its weight and bias, [w_offset, b_offset + out).
  template <typename F>
  void ForEachBranchLayer(Branch b, F&& f) const {
    const Mlp& trunk = b == Branch::kPolicy ? pi_ : vf_;
    for (int i = 0; i < trunk.num_layers(); ++i) f(LayerBegin(trunk.layer(i)), LayerEnd(trunk.layer(i)));
    const LinearSlot& head = b == Branch::kPolicy ? action_ : value_;
    f(LayerBegin(head), LayerEnd(head));
  }

  // --- Inference path (any thread) ---
  void ReserveInference(InferenceWorkspace& ws, int max_batch) const;
  // policy: Pack() of a parameter snapshot. Any batch size; ws is sized on first use (up to kInferChunk
  // columns), nothing is allocated afterwards. Results per sample do not depend on the batch and are bitwise equal
  // to Forward()'s on the same params (see kInferChunk).
  void Infer(PackedParams policy, const ConstMatrixRef& obs, InferenceWorkspace& ws, MatrixRef logits_out,
             MatrixRef values_out) const;
  void Infer(PackedParams policy, const ConstMatrixRef& obs, InferenceWorkspace& ws, MatrixRef logits_out,
             MatrixRef values_out, MatrixRef latent_out) const;
  // One head's outputs alone, bitwise Infer's: kPolicy -> logits, kValue -> values (and the value latent phi(s) when
  // latent_out is given). The other branch's trunk is not run, so an actor that needs no values, or a pass that
  // needs no actions, costs half. With a shared trunk both heads read one trunk, which runs either way.
  void InferBranch(Branch b, PackedParams policy, const ConstMatrixRef& obs, InferenceWorkspace& ws, MatrixRef out,
                   MatrixRef* latent_out = nullptr) const;

 private:
  void ForwardImpl(const float* packed, const ConstMatrixRef& obs, InferenceWorkspace& ws, InputForm form) const;
  // One branch's trunk and head over the chunk `obs` into ws.logits or ws.values (Forward's and Infer's one pass).
  void ForwardBranchImpl(Branch b, const float* packed, const ConstMatrixRef& obs, InferenceWorkspace& ws,
                         InputForm form) const;
  // Infer in chunks of kInferChunk; a null output is not computed, and its branch is skipped when it has its own trunk.
  void InferImpl(const float* packed, const ConstMatrixRef& obs, InferenceWorkspace& ws, MatrixRef* logits_out,
                 MatrixRef* values_out, MatrixRef* latent_out) const;
  const Mlp& vf_chain() const { return config_.shared_trunk ? pi_ : vf_; }
  // One layer's packed copy from `params` (Pack's and PackRange's one call to PackLinear).
  void PackLayer(const float* params, float* packed, const LinearSlot& s) const;
  // PackLayer from the live parameters for the training passes: a first layer compacted to the input rows if set.
  void PackTrainingLayer(float* packed, const LinearSlot& s) const;
  static std::size_t LayerBegin(const LinearSlot& s) { return s.w_offset; }
  static std::size_t LayerEnd(const LinearSlot& s) { return s.b_offset + static_cast<std::size_t>(s.out); }
  // f(slot) for every layer: the trunks' in order, then the two heads.
  template <typename F>
  void ForEachLayer(F&& f) const {
    for (const Mlp* m : {&pi_, &vf_}) {
      for (int i = 0; i < m->num_layers(); ++i) f(m->layer(i));
    }
    f(action_);
    f(value_);
  }
  const MlpWorkspace& vf_ws(const InferenceWorkspace& ws) const { return config_.shared_trunk ? ws.pi : ws.vf; }

  ActorCriticConfig config_;
  Mlp pi_, vf_;  // vf_ is empty when shared
  LinearSlot action_, value_;
  std::vector<TensorSlot> tensors_;
  std::size_t num_params_ = 0;
  std::size_t packed_size_ = 0;
  Vector params_, grads_;
  std::vector<float> packed_;  // Forward's packed copy of params_, refreshed on every Forward

  const InputRows* input_rows_ = nullptr;  // SetInputRows
  InputForm training_form_ = InputForm::kFloats;  // SetPairedObs

  // Training state of the member-workspace path.
  TrainingWorkspace ws_;
  static Eigen::Map<const Matrix, 0, Eigen::OuterStride<>> LastObs(const TrainingWorkspace& ws) {
    return {ws.obs_data, ws.obs_rows, ws.batch, Eigen::OuterStride<>(ws.obs_stride)};
  }
};

// One owned packed copy of a network's weights, refreshed in place when the parameters change (allocates on first
// use only). For a caller that holds flat parameters and runs Infer on them (sync rollout, evaluation, render).
class PackedPolicy {
 public:
  PackedParams Pack(const ActorCritic& net, const float* params) {
    data_.resize(net.packed_size());
    net.Pack(params, data_.data());
    return view();
  }
  PackedParams view() const { return {data_.data()}; }

 private:
  std::vector<float> data_;
};

}  // namespace gridppo::nn
