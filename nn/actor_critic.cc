// SB3-layout actor-critic MLP; see actor_critic.h.
#include "nn/actor_critic.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "nn/clip_grad_norm.h"
#include "nn/dense_forward.h"
#include "nn/linear.h"
#include "engine/base/json_dom.h"

namespace gridppo::nn {
namespace {

std::string WidthsString(const std::vector<int>& w) {
  std::string s = "[";
  for (std::size_t i = 0; i < w.size(); ++i) s += (i ? ", " : "") + std::to_string(w[i]);
  return s + "]";
}

void ValidateWidths(const char* field, const std::vector<int>& widths) {
  for (int w : widths) {
    if (w <= 0) {
      throw std::invalid_argument(std::string("nn.") + field + " entries must be > 0 (got " + WidthsString(widths) +
                                  ")");
    }
  }
}

}  // namespace

void Validate(const ActorCriticConfig& c) {
  if (c.obs_dim <= 0) throw std::invalid_argument("nn.obs_dim must be > 0 (got " + std::to_string(c.obs_dim) + ")");
  if (c.n_actions < 2) {
    throw std::invalid_argument("nn.n_actions must be >= 2 (got " + std::to_string(c.n_actions) + ")");
  }
  ValidateWidths("pi_widths", c.pi_widths);
  ValidateWidths("vf_widths", c.vf_widths);
  CheckPrecisionSupported(c.precision);
}

std::string ToJson(const ActorCriticConfig& c) {
  nlohmann::json j;
  j["obs_dim"] = c.obs_dim;
  j["n_actions"] = c.n_actions;
  j["pi_widths"] = c.pi_widths;
  j["vf_widths"] = c.vf_widths;
  j["activation"] = std::string(ToString(c.activation));
  j["shared_trunk"] = c.shared_trunk;
  j["init"] = std::string(ToString(c.init));
  j["precision"] = std::string(ToString(c.precision));
  return j.dump();
}

ActorCriticConfig ActorCriticConfigFromJson(const std::string& json) {
  ActorCriticConfig c;
  // From a checkpoint's metadata, which may be up to 100 MB: freed without allocating (engine/base/json_dom.h), and
  // {"pi_widths": [64, 64], ...} nests 2 levels.
  support::OwnedJson<nlohmann::json> owned;
  nlohmann::json& j = owned.value;
  try {
    support::ParseInto(j, json.begin(), json.end(), 4);
    c.obs_dim = j.at("obs_dim").get<int>();
    c.n_actions = j.at("n_actions").get<int>();
    c.pi_widths = j.at("pi_widths").get<std::vector<int>>();
    c.vf_widths = j.at("vf_widths").get<std::vector<int>>();
    c.shared_trunk = j.at("shared_trunk").get<bool>();
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("nn config JSON is invalid: ") + e.what());
  } catch (const support::NestingError& e) {
    throw std::invalid_argument(std::string("nn config JSON is invalid: ") + e.what());
  }
  try {
    c.activation = ParseActivation(j.at("activation").get<std::string>());
    c.init = ParseInit(j.at("init").get<std::string>());
    if (j.contains("precision")) c.precision = ParsePrecision(j.at("precision").get<std::string>());
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("nn config JSON is invalid: ") + e.what());
  }
  Validate(c);
  return c;
}

ActorCritic::ActorCritic(const ActorCriticConfig& config, std::uint64_t init_seed) : config_(config) {
  Validate(config_);
  // Layout in policy.parameters() order: trunk(s), action_net, value_net.
  pi_ = Mlp(config_.obs_dim, config_.pi_widths, config_.activation, config_.precision, 0, 0);
  std::size_t offset = pi_.param_end();
  std::size_t packed = pi_.packed_end();
  if (!config_.shared_trunk) {
    vf_ = Mlp(config_.obs_dim, config_.vf_widths, config_.activation, config_.precision, offset, packed);
    offset = vf_.param_end();
    packed = vf_.packed_end();
  }
  auto head = [this, &offset, &packed](int in, int out) {
    LinearSlot s{in, out, offset, offset + static_cast<std::size_t>(in) * static_cast<std::size_t>(out), packed};
    offset = s.b_offset + static_cast<std::size_t>(out);
    packed += PackedLinearSize(config_.precision, in, out);
    return s;
  };
  action_ = head(pi_.out_dim(), config_.n_actions);
  value_ = head(vf_chain().out_dim(), 1);
  num_params_ = offset;
  packed_size_ = packed;
  packed_.resize(packed_size_);

  auto add = [this](const std::string& prefix, const LinearSlot& s) {
    tensors_.push_back({prefix + ".weight", {s.out, s.in}, s.w_offset, static_cast<std::size_t>(s.out) * s.in});
    tensors_.push_back({prefix + ".bias", {s.out}, s.b_offset, static_cast<std::size_t>(s.out)});
  };
  const std::string pi_name = config_.shared_trunk ? "mlp_extractor.shared_net." : "mlp_extractor.policy_net.";
  for (int i = 0; i < pi_.num_layers(); ++i) add(pi_name + std::to_string(2 * i), pi_.layer(i));
  for (int i = 0; i < vf_.num_layers(); ++i) add("mlp_extractor.value_net." + std::to_string(2 * i), vf_.layer(i));
  add("action_net", action_);
  add("value_net", value_);

  params_ = Vector::Zero(static_cast<Eigen::Index>(num_params_));
  grads_ = Vector::Zero(static_cast<Eigen::Index>(num_params_));

  // One stream per Linear layer, numbered in parameter order.
  std::uint64_t layer_index = 0;
  auto init_layer = [&](const LinearSlot& s, double gain) {
    InitStream stream(init_seed, layer_index);
    ++layer_index;
    if (config_.init == Init::kOrthogonal) {
      InitLinearOrthogonal(WeightT(params_.data(), s), Bias(params_.data(), s), gain, stream);
    } else {
      InitLinearDefault(WeightT(params_.data(), s), Bias(params_.data(), s), stream);
    }
  };
  const double hidden_gain = std::sqrt(2.0);  // SB3 uses sqrt(2) for mlp_extractor whatever the activation
  for (int i = 0; i < pi_.num_layers(); ++i) init_layer(pi_.layer(i), hidden_gain);
  for (int i = 0; i < vf_.num_layers(); ++i) init_layer(vf_.layer(i), hidden_gain);
  init_layer(action_, 0.01);
  init_layer(value_, 1.0);
}

const TensorSlot& ActorCritic::tensor(const std::string& name) const {
  for (const TensorSlot& t : tensors_) {
    if (t.name == name) return t;
  }
  throw std::invalid_argument("unknown parameter tensor '" + name + "'");
}

MatrixMap ActorCritic::ParamMap(const std::string& name) {
  const TensorSlot& t = tensor(name);
  const Eigen::Index rows = t.shape.size() == 2 ? t.shape[1] : t.shape[0];
  const Eigen::Index cols = t.shape.size() == 2 ? t.shape[0] : 1;
  return MatrixMap(params_.data() + t.offset, rows, cols);
}

void ActorCritic::PackLayer(const float* params, float* packed, const LinearSlot& s) const {
  PackLinear(config_.precision, params + s.w_offset, params + s.b_offset, s.in, s.out, packed + s.packed_offset);
}

void ActorCritic::PackTrainingLayer(float* packed, const LinearSlot& s) const {
  PackLayer(params_.data(), packed, s);
  const bool first = (pi_.num_layers() > 0 && s.w_offset == pi_.layer(0).w_offset) ||
                     (vf_.num_layers() > 0 && s.w_offset == vf_.layer(0).w_offset);
  if (first && input_rows_ != nullptr) input_rows_->CompactPacked(packed + s.packed_offset, s.out);
}

bool ActorCritic::CanSkipInputRows() const {
  return config_.precision == Precision::kFloat32 && pi_.num_layers() > 0 &&
         (config_.shared_trunk || vf_.num_layers() > 0);
}

void ActorCritic::SetInputRows(const InputRows* rows) {
  assert(rows == nullptr || (CanSkipInputRows() && rows->dim() == config_.obs_dim));
  input_rows_ = rows;
}

bool ActorCritic::CanPairObs() const {
  return config_.precision == Precision::kBf16 && pi_.num_layers() > 0 &&
         (config_.shared_trunk || vf_.num_layers() > 0);
}

void ActorCritic::SetPairedObs(bool on) {
  assert(!on || CanPairObs());
  training_form_ = on ? InputForm::kBf16Pairs : InputForm::kFloats;
}

void ActorCritic::Pack(const float* params, float* packed) const {
  ForEachLayer([&](const LinearSlot& s) { PackLayer(params, packed, s); });
}

void ActorCritic::TensorSumSquares(std::span<const float> grads, std::size_t begin, std::size_t end,
                                   std::span<double> sums) const {
  assert(grads.size() == num_params_ && sums.size() == tensors_.size());
  for (std::size_t t = 0; t < tensors_.size(); ++t) {
    const TensorSlot& slot = tensors_[t];
    if (slot.offset >= begin && slot.offset + slot.size <= end) sums[t] = SumSquares(grads.subspan(slot.offset, slot.size));
  }
}

float ActorCritic::GradNorm(std::span<const float> grads) const {
  std::vector<double> sums(tensors_.size());
  TensorSumSquares(grads, 0, num_params_, sums);
  return NormOfSums(sums);
}

std::size_t ActorCritic::LayerCut(std::size_t offset) const {
  const auto distance = [offset](std::size_t c) { return c > offset ? c - offset : offset - c; };
  std::size_t cut = num_params_;
  ForEachLayer([&](const LinearSlot& s) {
    if (distance(s.w_offset) < distance(cut) || (distance(s.w_offset) == distance(cut) && s.w_offset < cut)) {
      cut = s.w_offset;
    }
  });
  return cut;
}

void ActorCritic::PackRange(float* packed, std::size_t begin, std::size_t end) const {
  ForEachLayer([&](const LinearSlot& s) {
    if (s.w_offset >= begin && s.w_offset < end) PackTrainingLayer(packed, s);
  });
}

void ActorCritic::ReserveInference(InferenceWorkspace& ws, int max_batch) const {
  if (max_batch <= ws.capacity) return;
  ws.pi.Reserve(pi_, max_batch);
  ws.vf.Reserve(vf_, max_batch);
  ws.logits.resize(config_.n_actions, max_batch);
  ws.values.resize(1, max_batch);
  ws.capacity = max_batch;
}

void ActorCritic::ForwardBranchImpl(Branch b, const float* packed, const ConstMatrixRef& obs,
                                    InferenceWorkspace& ws, InputForm form) const {
  assert(form == InputForm::kBf16Pairs ? obs.rows() == PairedRows(config_.obs_dim)
                                       : obs.rows() == config_.obs_dim ||
                                             (input_rows_ != nullptr && obs.rows() == input_rows_->count()));
  const auto batch = static_cast<int>(obs.cols());
  ReserveInference(ws, batch);
  const bool policy = b == Branch::kPolicy;
  const Mlp& trunk = policy ? pi_ : vf_chain();
  MlpWorkspace& trunk_ws = policy || config_.shared_trunk ? ws.pi : ws.vf;
  trunk.Forward(packed, obs, trunk_ws, form);
  auto out = (policy ? ws.logits : ws.values).leftCols(batch);
  LinearForward(config_.precision, packed + (policy ? action_ : value_).packed_offset,
                trunk.Output(obs, trunk_ws, batch), out);
}

void ActorCritic::ForwardImpl(const float* packed, const ConstMatrixRef& obs, InferenceWorkspace& ws,
                              InputForm form) const {
  ForwardBranchImpl(Branch::kPolicy, packed, obs, ws, form);
  if (!config_.shared_trunk) {
    ForwardBranchImpl(Branch::kValue, packed, obs, ws, form);
    return;
  }
  const auto batch = static_cast<int>(obs.cols());
  auto values = ws.values.leftCols(batch);
  LinearForward(config_.precision, packed + value_.packed_offset, pi_.Output(obs, ws.pi, batch), values);
}

void ActorCritic::InferImpl(const float* packed, const ConstMatrixRef& obs, InferenceWorkspace& ws,
                            MatrixRef* logits_out, MatrixRef* values_out, MatrixRef* latent_out) const {
  const Eigen::Index batch = obs.cols();
  assert(obs.rows() == config_.obs_dim && (logits_out != nullptr || values_out != nullptr));
  assert((logits_out == nullptr || logits_out->cols() == batch) && (values_out == nullptr || values_out->cols() == batch));
  // Chunking only bounds the workspace: a column's numbers do not depend on the chunk it is in (dense_forward.h).
  ReserveInference(ws, static_cast<int>(std::min<Eigen::Index>(batch, kInferChunk)));
  // A shared trunk feeds both heads, so a single head still needs ForwardImpl's whole pass.
  const bool both = (logits_out != nullptr && values_out != nullptr) || config_.shared_trunk;
  for (Eigen::Index c0 = 0; c0 < batch; c0 += kInferChunk) {
    const Eigen::Index n = std::min<Eigen::Index>(kInferChunk, batch - c0);
    const ConstMatrixRef chunk = obs.middleCols(c0, n);
    if (both) {
      ForwardImpl(packed, chunk, ws, InputForm::kFloats);
    } else {
      ForwardBranchImpl(logits_out != nullptr ? Branch::kPolicy : Branch::kValue, packed, chunk, ws,
                        InputForm::kFloats);
    }
    if (logits_out != nullptr) logits_out->middleCols(c0, n) = ws.logits.leftCols(n);
    if (values_out != nullptr) values_out->middleCols(c0, n) = ws.values.leftCols(n);
    if (latent_out != nullptr) {
      if (vf_chain().num_layers() == 0) {
        latent_out->middleCols(c0, n) = chunk;
      } else {
        latent_out->middleCols(c0, n) = vf_ws(ws).h.back().leftCols(n);
      }
    }
  }
}

void ActorCritic::Infer(PackedParams policy, const ConstMatrixRef& obs, InferenceWorkspace& ws, MatrixRef logits_out,
                        MatrixRef values_out) const {
  InferImpl(policy.data, obs, ws, &logits_out, &values_out, nullptr);
}

void ActorCritic::Infer(PackedParams policy, const ConstMatrixRef& obs, InferenceWorkspace& ws, MatrixRef logits_out,
                        MatrixRef values_out, MatrixRef latent_out) const {
  InferImpl(policy.data, obs, ws, &logits_out, &values_out, &latent_out);
}

void ActorCritic::InferBranch(Branch b, PackedParams policy, const ConstMatrixRef& obs, InferenceWorkspace& ws,
                              MatrixRef out, MatrixRef* latent_out) const {
  assert(b == Branch::kValue || latent_out == nullptr);
  if (b == Branch::kPolicy) {
    InferImpl(policy.data, obs, ws, &out, nullptr, nullptr);
  } else {
    InferImpl(policy.data, obs, ws, nullptr, &out, latent_out);
  }
}

void ActorCritic::ReserveTraining(TrainingWorkspace& ws, int max_batch) const {
  ReserveInference(ws.fwd, max_batch);
  ws.fwd.pi.ReserveSkipping(pi_);
  ws.fwd.vf.ReserveSkipping(vf_);
  if (ws.dpi.cols() < max_batch) {
    ws.dpi.resize(pi_.out_dim(), max_batch);
    ws.dvf.resize(vf_chain().out_dim(), max_batch);
  }
}

void ActorCritic::Reserve(int max_batch) { ReserveTraining(ws_, max_batch); }

PackedParams ActorCritic::PackParams() {
  ForEachLayer([&](const LinearSlot& s) { PackTrainingLayer(packed_.data(), s); });
  return {packed_.data()};
}

void ActorCritic::Forward(PackedParams packed, const ConstMatrixRef& obs, TrainingWorkspace& ws) const {
  assert(obs.rows() == TrainingObsRows());
  ReserveTraining(ws, static_cast<int>(obs.cols()));
  ForwardImpl(packed.data, obs, ws.fwd, training_form_);
  ws.obs_data = obs.data();
  ws.obs_rows = obs.rows();
  ws.obs_stride = obs.outerStride();
  ws.batch = static_cast<int>(obs.cols());
}

void ActorCritic::ForwardBranch(Branch b, PackedParams packed, const ConstMatrixRef& obs,
                                TrainingWorkspace& ws) const {
  assert(!config_.shared_trunk && obs.rows() == TrainingObsRows());
  ReserveTraining(ws, static_cast<int>(obs.cols()));
  ForwardBranchImpl(b, packed.data, obs, ws.fwd, training_form_);
  ws.obs_data = obs.data();
  ws.obs_rows = obs.rows();
  ws.obs_stride = obs.outerStride();
  ws.batch = static_cast<int>(obs.cols());
}

void ActorCritic::BackwardBranch(Branch b, TrainingWorkspace& ws, const ConstMatrixRef& d_out,
                                 std::span<float> grads) const {
  const int batch = ws.batch;
  assert(!config_.shared_trunk && d_out.cols() == batch && grads.size() == num_params_);
  const auto obs_map = LastObs(ws);
  const ConstMatrixRef obs(obs_map);
  const float* p = params_.data();
  float* g = grads.data();
  const bool policy = b == Branch::kPolicy;
  const Mlp& trunk = policy ? pi_ : vf_;
  const LinearSlot& head = policy ? action_ : value_;
  MlpWorkspace& trunk_ws = policy ? ws.fwd.pi : ws.fwd.vf;
  auto d_latent = (policy ? ws.dpi : ws.dvf).leftCols(batch);
  MatrixRef d_latent_ref(d_latent);
  LinearBackward(config_.precision, WeightT(p, head), trunk.Output(obs, trunk_ws, batch), d_out, WeightT(g, head),
                 Bias(g, head), &d_latent_ref);
  trunk.Backward(p, obs, trunk_ws, d_latent, g, nullptr, input_rows_, training_form_);
}

void ActorCritic::Forward(const ConstMatrixRef& obs) {
  Forward(PackParams(), obs, ws_);  // the parameters changed since the last Forward (an optimizer step)
}

ConstMatrixRef ActorCritic::value_latent() const {
  return vf_chain().Output(LastObs(ws_), vf_ws(ws_.fwd), ws_.batch);
}

ConstMatrixRef ActorCritic::policy_latent() const {
  return pi_.Output(LastObs(ws_), ws_.fwd.pi, ws_.batch);
}

void ActorCritic::Backward(const ConstMatrixRef& dlogits, const ConstMatrixRef& dvalues) {
  Backward(ws_, dlogits, dvalues, grads());
}

void ActorCritic::Backward(TrainingWorkspace& ws, const ConstMatrixRef& dlogits, const ConstMatrixRef& dvalues,
                           std::span<float> grads) const {
  const int batch = ws.batch;
  assert(dlogits.cols() == batch && dvalues.cols() == batch && grads.size() == num_params_);
  const auto obs_map = LastObs(ws);
  const ConstMatrixRef obs(obs_map);
  const float* p = params_.data();
  float* g = grads.data();
  auto dpi = ws.dpi.leftCols(batch);
  MatrixRef dpi_ref(dpi);
  // Heads: dL/dW = dz * latent^T, dL/db = sum dz, dL/dlatent = W^T dz.
  LinearBackward(config_.precision, WeightT(p, action_), pi_.Output(obs, ws.fwd.pi, batch), dlogits,
                 WeightT(g, action_), Bias(g, action_), &dpi_ref);
  auto dvf = ws.dvf.leftCols(batch);
  MatrixRef dvf_ref(dvf);
  if (config_.shared_trunk) {
    // Both heads read the shared latent: dL/dh = Wa^T dlogits + Wv^T dvalues.
    LinearBackward(config_.precision, WeightT(p, value_), pi_.Output(obs, ws.fwd.pi, batch), dvalues,
                   WeightT(g, value_), Bias(g, value_), &dvf_ref);
    dpi += dvf;
    pi_.Backward(p, obs, ws.fwd.pi, dpi, g, nullptr, input_rows_, training_form_);
    return;
  }
  LinearBackward(config_.precision, WeightT(p, value_), vf_.Output(obs, ws.fwd.vf, batch), dvalues,
                 WeightT(g, value_), Bias(g, value_), &dvf_ref);
  pi_.Backward(p, obs, ws.fwd.pi, dpi, g, nullptr, input_rows_, training_form_);
  vf_.Backward(p, obs, ws.fwd.vf, dvf, g, nullptr, input_rows_, training_form_);
}

}  // namespace gridppo::nn
