// ActorCritic: SB3 parameter layout, forward against a plain re-implementation, Infer == Forward (also from
// several threads at once), finite-difference checks of Backward for separate and shared trunks, config errors.
#include "nn/actor_critic.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <thread>

#include "nn/categorical.h"
#include "nn/clip_grad_norm.h"
#include "nn/dense_backward.h"
#include "test_util.h"

namespace gridppo::nn {
namespace {

using testing::RandomMatrix;

TEST(ActorCriticTest, LayoutIsSb3ParameterOrder) {
  const ActorCritic net(ActorCriticConfig{}, 1);
  const std::vector<std::pair<std::string, std::vector<std::int64_t>>> expect = {
      {"mlp_extractor.policy_net.0.weight", {64, 147}}, {"mlp_extractor.policy_net.0.bias", {64}},
      {"mlp_extractor.policy_net.2.weight", {64, 64}},  {"mlp_extractor.policy_net.2.bias", {64}},
      {"mlp_extractor.value_net.0.weight", {64, 147}},  {"mlp_extractor.value_net.0.bias", {64}},
      {"mlp_extractor.value_net.2.weight", {64, 64}},   {"mlp_extractor.value_net.2.bias", {64}},
      {"action_net.weight", {7, 64}},                   {"action_net.bias", {7}},
      {"value_net.weight", {1, 64}},                    {"value_net.bias", {1}}};
  ASSERT_EQ(net.tensors().size(), expect.size());
  std::size_t offset = 0;
  for (std::size_t i = 0; i < expect.size(); ++i) {
    EXPECT_EQ(net.tensors()[i].name, expect[i].first);
    EXPECT_EQ(net.tensors()[i].shape, expect[i].second);
    EXPECT_EQ(net.tensors()[i].offset, offset) << "tensors must be packed back to back";
    offset += net.tensors()[i].size;
  }
  EXPECT_EQ(net.num_params(), offset);
  EXPECT_EQ(net.num_params(), 2u * (64 * 147 + 64 + 64 * 64 + 64) + 7 * 64 + 7 + 64 + 1);
}

TEST(ActorCriticTest, SharedTrunkLayout) {
  ActorCriticConfig cfg;
  cfg.shared_trunk = true;
  cfg.pi_widths = {32};
  const ActorCritic net(cfg, 1);
  ASSERT_EQ(net.tensors().size(), 6u);
  EXPECT_EQ(net.tensors()[0].name, "mlp_extractor.shared_net.0.weight");
  EXPECT_EQ(net.tensors()[4].name, "value_net.weight");
  EXPECT_EQ(net.tensors()[4].shape, (std::vector<std::int64_t>{1, 32}));
}

// y = W x + b with W read as PyTorch row-major [out, in] from the flat vector, in double.
Eigen::MatrixXd TorchLinear(const ActorCritic& net, const std::string& name, const Eigen::MatrixXd& x) {
  const TensorSlot& w = net.tensor(name + ".weight");
  const TensorSlot& b = net.tensor(name + ".bias");
  Eigen::MatrixXd out(w.shape[0], x.cols());
  for (std::int64_t o = 0; o < w.shape[0]; ++o) {
    for (Eigen::Index c = 0; c < x.cols(); ++c) {
      double s = net.params()[b.offset + static_cast<std::size_t>(o)];
      for (std::int64_t i = 0; i < w.shape[1]; ++i) {
        s += static_cast<double>(net.params()[w.offset + static_cast<std::size_t>(o * w.shape[1] + i)]) * x(i, c);
      }
      out(o, c) = s;
    }
  }
  return out;
}

TEST(ActorCriticTest, ForwardMatchesPlainPyTorchFormula) {
  ActorCriticConfig cfg;
  cfg.init = Init::kDefault;  // non-zero biases, so bias handling is checked too
  ActorCritic net(cfg, 11);
  const Matrix obs = RandomMatrix(147, 10, 12);
  net.Forward(obs);
  const Eigen::MatrixXd x = obs.cast<double>();
  const Eigen::MatrixXd hp =
      TorchLinear(net, "mlp_extractor.policy_net.2", TorchLinear(net, "mlp_extractor.policy_net.0", x).array().tanh().matrix())
          .array().tanh().matrix();
  const Eigen::MatrixXd hv =
      TorchLinear(net, "mlp_extractor.value_net.2", TorchLinear(net, "mlp_extractor.value_net.0", x).array().tanh().matrix())
          .array().tanh().matrix();
  EXPECT_LT((net.logits().cast<double>() - TorchLinear(net, "action_net", hp)).cwiseAbs().maxCoeff(), 2e-6);
  EXPECT_LT((net.values().cast<double>() - TorchLinear(net, "value_net", hv)).cwiseAbs().maxCoeff(), 2e-6);
  EXPECT_LT((net.value_latent().cast<double>() - hv).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(ActorCriticTest, InferMatchesForwardAndDoesNotDependOnTheBatch) {
  ActorCritic net(ActorCriticConfig{}, 3);
  const Matrix obs = RandomMatrix(147, 37, 4);
  net.Forward(obs);
  const std::vector<float> snapshot(net.params().begin(), net.params().end());
  PackedPolicy packed;
  const PackedParams policy = packed.Pack(net, snapshot.data());
  InferenceWorkspace ws;
  Matrix logits(7, 37), values(1, 37), latent(64, 37);
  net.Infer(policy, obs, ws, logits, values, latent);
  EXPECT_LT((logits - net.logits()).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_LT((values - net.values()).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_LT((latent - net.value_latent()).cwiseAbs().maxCoeff(), 1e-6f);
  // Bitwise: each sample alone, and inside other batches at other positions, gives the same numbers.
  for (Eigen::Index c = 0; c < 37; ++c) {
    Matrix l1(7, 1), v1(1, 1);
    net.Infer(policy, obs.col(c), ws, l1, v1);
    ASSERT_TRUE(l1 == logits.col(c) && v1 == values.col(c)) << "column " << c;
  }
  Matrix l5(7, 5), v5(1, 5);
  net.Infer(policy, obs.middleCols(13, 5), ws, l5, v5);
  EXPECT_TRUE(l5 == logits.middleCols(13, 5) && v5 == values.middleCols(13, 5));
}

// What the learner relies on for ratio == 1 on its first minibatch: the rollout's Infer (batch 1, or env blocks of
// any width) and the update's Forward (minibatches gathered from anywhere) give the same bits for a column.
std::vector<Precision> PrecisionsHere() {
  if (CpuHasBf16()) return {Precision::kFloat32, Precision::kBf16};
  return {Precision::kFloat32};
}

TEST(ActorCriticTest, InferIsBitwiseForwardForEveryBatchSizeAndOffset) {
  for (const auto& [shared, precision] : [] {
         std::vector<std::pair<bool, Precision>> cases;
         for (bool s : {false, true}) {
           for (Precision p : PrecisionsHere()) cases.emplace_back(s, p);
         }
         return cases;
       }()) {
    ActorCriticConfig cfg;
    cfg.shared_trunk = shared;
    cfg.precision = precision;
    cfg.init = Init::kDefault;  // non-zero biases
    ActorCritic net(cfg, 5);
    const Matrix obs = RandomMatrix(147, 311, 6);
    net.Forward(obs);
    const Matrix logits = net.logits(), values = net.values();
    const std::vector<float> snapshot(net.params().begin(), net.params().end());
    PackedPolicy packed;
    const PackedParams policy = packed.Pack(net, snapshot.data());
    InferenceWorkspace ws;
    Matrix l(7, 300), v(1, 300);
    for (int batch = 1; batch <= 300; ++batch) {
      const int offset = (batch * 7) % 11;  // odd and even offsets
      net.Infer(policy, obs.middleCols(offset, batch), ws, l.leftCols(batch), v.leftCols(batch));
      ASSERT_TRUE(l.leftCols(batch) == logits.middleCols(offset, batch) &&
                  v.leftCols(batch) == values.middleCols(offset, batch))
          << "shared " << shared << " " << ToString(precision) << " batch " << batch << " offset " << offset;
    }
    // And Forward itself on minibatch-sized slices at other offsets.
    for (int batch : {1, 3, 64, 65, 257}) {
      net.Forward(obs.middleCols(17, batch));
      ASSERT_TRUE(net.logits() == logits.middleCols(17, batch) && net.values() == values.middleCols(17, batch))
          << "Forward batch " << batch;
    }
  }
}

TEST(ActorCriticTest, InferRunsConcurrentlyFromManyThreads) {
  const ActorCritic net(ActorCriticConfig{}, 3);
  const Matrix obs = RandomMatrix(147, 40, 5);
  PackedPolicy packed;
  const PackedParams policy = packed.Pack(net, net.params().data());
  InferenceWorkspace ws0;
  Matrix logits(7, 40), values(1, 40);
  net.Infer(policy, obs, ws0, logits, values);
  std::vector<int> ok(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      InferenceWorkspace ws;
      Matrix l(7, 40), v(1, 40);
      bool same = true;
      for (int rep = 0; rep < 50; ++rep) {
        net.Infer(policy, obs, ws, l, v);
        same = same && l == logits && v == values;
      }
      ok[static_cast<std::size_t>(t)] = same;
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_TRUE(ok[static_cast<std::size_t>(t)]) << "thread " << t;
}

// L = sum_i (c_lp * logp(a_i) + c_ent * H_i + c_v * V_i^2): exercises both heads and both trunks.
void CheckFullGradient(const ActorCriticConfig& cfg) {
  ActorCritic net(cfg, 21);
  const int b = 6;
  const Matrix obs = RandomMatrix(cfg.obs_dim, b, 22);
  std::vector<std::int32_t> actions(b);
  std::vector<float> c_lp(b), c_ent(b, 0.05f);
  for (int i = 0; i < b; ++i) {
    actions[static_cast<std::size_t>(i)] = (i * 2) % cfg.n_actions;
    c_lp[static_cast<std::size_t>(i)] = 0.5f - 0.2f * static_cast<float>(i);
  }
  const float c_v = 0.3f;
  auto loss = [&]() {
    net.Forward(obs);
    Matrix logp(cfg.n_actions, b);
    LogSoftmax(net.logits(), logp);
    std::vector<float> lp(b), h(b);
    LogProb(logp, actions, lp);
    Entropy(logp, h);
    double s = 0;
    for (int i = 0; i < b; ++i) {
      const auto k = static_cast<std::size_t>(i);
      s += c_lp[k] * lp[k] + c_ent[k] * h[k] + c_v * static_cast<double>(net.values()(0, i)) * net.values()(0, i);
    }
    return s;
  };
  loss();
  Matrix logp(cfg.n_actions, b), dlogits(cfg.n_actions, b);
  LogSoftmax(net.logits(), logp);
  CategoricalBackward(logp, actions, c_lp, c_ent, dlogits);
  const Matrix dvalues = 2.0f * c_v * net.values();
  net.Backward(dlogits, dvalues);
  const std::vector<float> grads(net.grads().begin(), net.grads().end());
  testing::ExpectGradientMatches(net.params().data(), net.num_params(), loss, grads.data(), 1e-3f, 5e-4, 5e-3,
                                 "actor-critic params");
}

TEST(ActorCriticTest, BackwardMatchesFiniteDifferencesSeparateTrunks) {
  ActorCriticConfig cfg;
  cfg.obs_dim = 9;
  cfg.n_actions = 4;
  cfg.pi_widths = {6, 5};
  cfg.vf_widths = {7};
  cfg.init = Init::kDefault;  // ortho's 0.01 head gain would make the policy gradients tiny
  CheckFullGradient(cfg);
  cfg.activation = Activation::kRelu;
  CheckFullGradient(cfg);
}

TEST(ActorCriticTest, BackwardMatchesFiniteDifferencesSharedTrunk) {
  ActorCriticConfig cfg;
  cfg.obs_dim = 8;
  cfg.n_actions = 3;
  cfg.pi_widths = {6, 5};
  cfg.shared_trunk = true;
  cfg.init = Init::kDefault;
  CheckFullGradient(cfg);
}

TEST(ActorCriticTest, BackwardOverwritesGradients) {
  ActorCritic net(ActorCriticConfig{}, 2);
  const Matrix obs = RandomMatrix(147, 4, 3);
  const Matrix dl = RandomMatrix(7, 4, 5), dv = RandomMatrix(1, 4, 6);
  net.Forward(obs);
  net.Backward(dl, dv);
  const std::vector<float> first(net.grads().begin(), net.grads().end());
  net.Backward(dl, dv);
  EXPECT_TRUE(std::equal(first.begin(), first.end(), net.grads().begin()));
}

TEST(ActorCriticTest, ConfigErrorsNameTheField) {
  auto message = [](ActorCriticConfig c) {
    try {
      Validate(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  ActorCriticConfig c;
  c.obs_dim = 0;
  EXPECT_EQ(message(c), "nn.obs_dim must be > 0 (got 0)");
  c = {};
  c.n_actions = 1;
  EXPECT_EQ(message(c), "nn.n_actions must be >= 2 (got 1)");
  c = {};
  c.vf_widths = {64, 0};
  EXPECT_EQ(message(c), "nn.vf_widths entries must be > 0 (got [64, 0])");
  EXPECT_THROW(ActorCriticConfigFromJson("{\"obs_dim\": 3}"), std::invalid_argument);
  // Nested past any config (a hostile checkpoint's metadata): refused while parsing, so the tree stays shallow
  // enough to free leaves first.
  try {
    ActorCriticConfigFromJson("{\"obs_dim\": " + std::string(10000, '[') + std::string(10000, ']') + "}");
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "nn config JSON is invalid: nested deeper than 4 levels");
  }
}

// A CPU without AVX512_BF16 (forced through the seam): bf16 is refused wherever a network config enters, with the
// key, the value and the missing feature named; float32 still runs.
TEST(ActorCriticTest, Bf16IsRefusedWithoutTheCpuFeature) {
  const ScopedCpuBf16Override lacks(false);
  const std::string want =
      "nn.precision = \"bf16\" needs the CPU feature AVX512_BF16 (vdpbf16ps), which this CPU lacks; use "
      "nn.precision = \"float32\"";
  ActorCriticConfig c;
  c.precision = Precision::kBf16;
  try {
    Validate(c);
    ADD_FAILURE() << "Validate accepted bf16";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), want);
  }
  EXPECT_THROW(ActorCritic(c, 1), std::invalid_argument);
  std::string json = ToJson(ActorCriticConfig{});
  json.replace(json.find("float32"), 7, "bf16");  // a bf16 checkpoint's config, read on this CPU
  EXPECT_THROW(ActorCriticConfigFromJson(json), std::invalid_argument);
  EXPECT_NO_THROW(ActorCritic(ActorCriticConfig{}, 1));
}

TEST(ActorCriticTest, PrecisionRoundTripsThroughTheConfigJson) {
  const ScopedCpuBf16Override has(true);  // the JSON only; no kernel runs
  ActorCriticConfig c;
  c.precision = Precision::kBf16;
  EXPECT_EQ(ActorCriticConfigFromJson(ToJson(c)).precision, Precision::kBf16);
  EXPECT_EQ(ActorCriticConfigFromJson(ToJson(ActorCriticConfig{})).precision, Precision::kFloat32);
  // A config written before the field existed reads as float32.
  std::string old = ToJson(ActorCriticConfig{});
  const std::size_t at = old.find(",\"precision\":\"float32\"");
  ASSERT_NE(at, std::string::npos) << old;
  old.erase(at, std::string(",\"precision\":\"float32\"").size());
  EXPECT_EQ(ActorCriticConfigFromJson(old).precision, Precision::kFloat32);
  try {
    ParsePrecision("fp16");
    ADD_FAILURE() << "fp16 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "nn.precision must be one of float32, bf16 (got 'fp16')");
  }
}

// bf16 gradients against float32's on the same parameters and data: every tensor's relative L2 error within 5 %.
// Each of the products between a loss gradient and a weight gradient (dX of up to two layers above, then dW) moves
// an element by at most ~2^-7 of its sum of absolute terms (dense_bf16.h); with random signs that sum runs a few
// times the element itself, so a few percent is bf16's own error, while a wrong layout or pairing gives O(1).
TEST(ActorCriticTest, Bf16GradientsAreFloat32sWithinBf16Error) {
  if (!CpuHasBf16()) GTEST_SKIP() << "this CPU lacks AVX512_BF16";
  for (const bool shared : {false, true}) {
    ActorCriticConfig f32;
    f32.shared_trunk = shared;
    if (shared) f32.vf_widths = {};
    f32.init = Init::kDefault;
    ActorCriticConfig b16 = f32;
    b16.precision = Precision::kBf16;
    ActorCritic a(f32, 3), b(b16, 3);
    const int batch = 77;
    const Matrix obs = RandomMatrix(147, batch, 4);
    const Matrix dl = RandomMatrix(7, batch, 5, 1.0f / batch), dv = RandomMatrix(1, batch, 6, 1.0f / batch);
    a.Forward(obs);
    b.Forward(obs);
    EXPECT_LT((a.logits() - b.logits()).norm(), 0.02 * a.logits().norm());
    a.Backward(dl, dv);
    b.Backward(dl, dv);
    for (const TensorSlot& t : a.tensors()) {
      const auto n = static_cast<Eigen::Index>(t.size);
      const ConstVectorMap ga(a.grads().data() + t.offset, n), gb(b.grads().data() + t.offset, n);
      EXPECT_LT((ga - gb).norm(), 0.05 * ga.norm()) << t.name << " shared " << shared;
    }
  }
}

// The two branches on their own, each with its own workspace, give the whole pass's logits, values and gradient
// bit for bit (float32 and bf16), write only their own tensors, and their layers cover every parameter once.
TEST(ActorCriticTest, BranchesGiveTheWholePassBitForBit) {
  for (const Precision precision : {Precision::kFloat32, Precision::kBf16}) {
    if (precision == Precision::kBf16 && !CpuHasBf16()) continue;
    ActorCriticConfig cfg;
    cfg.precision = precision;
    cfg.init = Init::kDefault;
    ActorCritic net(cfg, 5);
    const int batch = 45;
    const Matrix obs = RandomMatrix(147, batch, 7);
    const Matrix dl = RandomMatrix(7, batch, 8, 1.0f / batch), dv = RandomMatrix(1, batch, 9, 1.0f / batch);
    net.Forward(obs);
    net.Backward(dl, dv);
    const std::vector<float> whole(net.grads().begin(), net.grads().end());
    // Aligned like the net's own gradient: Eigen picks a product's code path, and so its rounding, by the alignment
    // of what it writes (loss.h, Shard).
    Vector parts_storage = Vector::Constant(static_cast<Eigen::Index>(net.num_params()), std::nanf(""));
    const std::span<float> parts(parts_storage.data(), net.num_params());
    std::vector<int> owner(net.num_params(), -1);
    const PackedParams packed = net.PackParams();
    TrainingWorkspace ws[2];
    for (const int b : {1, 0}) {
      const auto branch = b == 0 ? ActorCritic::Branch::kPolicy : ActorCritic::Branch::kValue;
      net.ForwardBranch(branch, packed, obs, ws[b]);
      net.BackwardBranch(branch, ws[b], b == 0 ? ConstMatrixRef(dl) : ConstMatrixRef(dv), parts);
      net.ForEachBranchLayer(branch, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          ASSERT_EQ(owner[i], -1) << "parameter " << i << " in two layers";
          owner[i] = b;
        }
      });
    }
    EXPECT_TRUE(ws[0].logits() == net.logits());
    EXPECT_TRUE(ws[1].values() == net.values());
    for (std::size_t i = 0; i < whole.size(); ++i) {
      ASSERT_NE(owner[i], -1) << "parameter " << i << " in no branch layer";
      ASSERT_EQ(parts[i], whole[i]) << "parameter " << i << ", branch " << owner[i];
    }
  }
}

// The two branches' passes (policy into ws[0], value into ws[1]) on one gradient vector, NaN where no branch wrote.
Vector BranchGradients(const ActorCritic& net, PackedParams packed, const Matrix& obs, const Matrix& dl,
                       const Matrix& dv, TrainingWorkspace (&ws)[2]) {
  Vector parts = Vector::Constant(static_cast<Eigen::Index>(net.num_params()), std::nanf(""));
  for (const int b : {0, 1}) {
    const auto branch = b == 0 ? ActorCritic::Branch::kPolicy : ActorCritic::Branch::kValue;
    net.ForwardBranch(branch, packed, obs, ws[b]);
    net.BackwardBranch(branch, ws[b], b == 0 ? ConstMatrixRef(dl) : ConstMatrixRef(dv),
                       {parts.data(), net.num_params()});
  }
  return parts;
}

// A net that skips the input rows which are zero in every column (SetInputRows, on obs holding the live rows only)
// gives the full pass's logits, values and gradient bit for bit: the member pass, the branches on a PackRange'd
// buffer, with separate and with shared trunks. Pack() for actors keeps every row meanwhile. (dW to rounding
// where the backward is Eigen's, whose order follows the shape: dense_backward.h.)
TEST(ActorCriticTest, SkippingZeroInputRowsGivesTheFullPassBitForBit) {
  for (const bool shared : {false, true}) {
    ActorCriticConfig cfg;
    cfg.shared_trunk = shared;
    cfg.init = Init::kDefault;
    ActorCritic full(cfg, 5), skip(cfg, 5);
    ASSERT_TRUE(skip.CanSkipInputRows());
    const int batch = 45;
    Matrix obs = RandomMatrix(147, batch, 7);
    for (int i = 2; i < 147; i += 3) obs.row(i).setZero();  // the state channel
    obs.row(4).setConstant(-0.0f);  // a colour row of negative zeros
    InputRows rows;
    rows.Reset(147);
    rows.Observe(obs.data(), batch);
    ASSERT_EQ(rows.count(), 97);
    Matrix live(rows.count(), batch);
    for (int c = 0; c < batch; ++c) rows.Select(obs.col(c).data(), live.col(c).data());
    const Matrix dl = RandomMatrix(7, batch, 8, 1.0f / batch), dv = RandomMatrix(1, batch, 9, 1.0f / batch);

    full.Forward(obs);
    full.Backward(dl, dv);
    skip.SetInputRows(&rows);
    skip.Forward(live);
    skip.Backward(dl, dv);
    const auto expect_same = [&](std::span<const float> got, const std::string& what) {
      for (std::size_t i = 0; i < got.size(); ++i) {
        if (kDenseBackwardFixedOrder) {
          ASSERT_EQ(got[i], full.grads()[i]) << what << ", parameter " << i << ", shared " << shared;
        } else {
          ASSERT_NEAR(got[i], full.grads()[i], 1e-5f * (1 + std::fabs(full.grads()[i]))) << what << " " << i;
        }
      }
    };
    EXPECT_TRUE(skip.logits() == full.logits()) << shared;
    EXPECT_TRUE(skip.values() == full.values()) << shared;
    expect_same(skip.grads(), "member pass");

    std::vector<float> snapshot(full.packed_size()), expect(full.packed_size());
    skip.Pack(skip.params().data(), snapshot.data());
    full.Pack(full.params().data(), expect.data());
    EXPECT_EQ(snapshot, expect) << "Pack() is for actors: it keeps every row";

    if (shared) continue;
    skip.PackRange(skip.packed_buffer(), 0, skip.num_params());
    TrainingWorkspace ws[2];
    const Vector parts = BranchGradients(skip, skip.PackedCurrent(), live, dl, dv, ws);
    EXPECT_TRUE(ws[0].logits() == full.logits());
    EXPECT_TRUE(ws[1].values() == full.values());
    expect_same({parts.data(), skip.num_params()}, "branches");
  }
}

// A bf16 net on obs already in pair words (SetPairedObs, ConvertToPairWords of each column) gives the pass on the
// float obs bit for bit: the member pass and the branches, with separate and with shared trunks. Infer keeps
// taking floats meanwhile.
TEST(ActorCriticTest, PairedObsGiveTheFloatObsPassBitForBit) {
  if (!CpuHasBf16()) GTEST_SKIP() << "this CPU lacks AVX512_BF16: the bf16 kernels cannot run here";
  for (const bool shared : {false, true}) {
    ActorCriticConfig cfg;
    cfg.shared_trunk = shared;
    cfg.precision = Precision::kBf16;
    cfg.init = Init::kDefault;
    ActorCritic floats(cfg, 5), paired(cfg, 5);
    ASSERT_TRUE(paired.CanPairObs());
    const int batch = 45, words = PairedRows(147);
    const Matrix obs = RandomMatrix(147, batch, 7);
    Matrix obs_words(words, batch);
    ConvertToPairWords(obs.data(), 147, 147, batch, obs_words.data(), words);
    const Matrix dl = RandomMatrix(7, batch, 8, 1.0f / batch), dv = RandomMatrix(1, batch, 9, 1.0f / batch);

    floats.Forward(obs);
    floats.Backward(dl, dv);
    paired.SetPairedObs(true);
    paired.Forward(obs_words);
    paired.Backward(dl, dv);
    const auto expect_same = [&](std::span<const float> got, const std::string& what) {
      for (std::size_t i = 0; i < got.size(); ++i) {
        ASSERT_TRUE(testing::SameBits(got[i], floats.grads()[i])) << what << ", parameter " << i << ", " << shared;
      }
    };
    EXPECT_TRUE(paired.logits() == floats.logits()) << shared;
    EXPECT_TRUE(paired.values() == floats.values()) << shared;
    expect_same(paired.grads(), "member pass");

    InferenceWorkspace iws;
    Matrix logits(7, batch), values(1, batch);
    paired.Infer(paired.PackedCurrent(), obs, iws, logits, values);
    EXPECT_TRUE(logits == floats.logits() && values == floats.values()) << "Infer takes floats";

    if (shared) continue;
    const PackedParams packed = paired.PackParams();
    TrainingWorkspace ws[2];
    const Vector parts = BranchGradients(paired, packed, obs_words, dl, dv, ws);
    EXPECT_TRUE(ws[0].logits() == floats.logits());
    EXPECT_TRUE(ws[1].values() == floats.values());
    expect_same({parts.data(), paired.num_params()}, "branches");
  }
}

TEST(ActorCriticTest, OnlyBf16NetsWithTrunksPairObs) {
  ActorCriticConfig cfg;
  EXPECT_FALSE(ActorCritic(cfg, 1).CanPairObs()) << "float32 has no pairs";
  if (!CpuHasBf16()) GTEST_SKIP() << "this CPU lacks AVX512_BF16: no bf16 net can be built here";
  cfg.precision = Precision::kBf16;
  EXPECT_TRUE(ActorCritic(cfg, 1).CanPairObs());
  cfg.vf_widths = {};
  EXPECT_FALSE(ActorCritic(cfg, 1).CanPairObs()) << "the value head reads the obs itself";
  cfg.shared_trunk = true;
  EXPECT_TRUE(ActorCritic(cfg, 1).CanPairObs());
  cfg.pi_widths = {};
  EXPECT_FALSE(ActorCritic(cfg, 1).CanPairObs()) << "both heads read the obs themselves";
}

TEST(ActorCriticTest, OnlyFloat32NetsWithTrunksSkipInputRows) {
  ActorCriticConfig cfg;
  EXPECT_TRUE(ActorCritic(cfg, 1).CanSkipInputRows());
  cfg.vf_widths = {};
  EXPECT_FALSE(ActorCritic(cfg, 1).CanSkipInputRows()) << "the value head reads the obs itself";
  cfg.shared_trunk = true;
  EXPECT_TRUE(ActorCritic(cfg, 1).CanSkipInputRows());
  if (CpuHasBf16()) {
    cfg.precision = Precision::kBf16;
    EXPECT_FALSE(ActorCritic(cfg, 1).CanSkipInputRows()) << "bf16 sums pairs of rows";
  }
}

// The clip norm is per tensor: sums taken over any ranges cut at layer starts, or over the branches' layers, give
// GradNorm's bits; it agrees with the flat nn::GradNorm to float rounding.
TEST(ActorCriticTest, GradNormFromTensorSumsOverAnyLayerCut) {
  ActorCriticConfig cfg;
  ActorCritic net(cfg, 9);
  std::vector<float> g(net.num_params());
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = std::sin(0.7f * static_cast<float>(i)) * (1 + i % 13);
  const float norm = net.GradNorm(g);
  EXPECT_NEAR(norm, nn::GradNorm(g), 1e-6 * norm);
  for (const int ranges : {1, 2, 3, 7}) {
    std::vector<double> sums(net.tensors().size(), std::nan(""));
    std::size_t begin = 0;
    for (int r = 1; r <= ranges; ++r) {
      const std::size_t end = r == ranges ? net.num_params() : net.LayerCut(r * net.num_params() / ranges);
      net.TensorSumSquares(g, begin, end, sums);
      begin = end;
    }
    EXPECT_EQ(NormOfSums(sums), norm) << ranges << " ranges";
  }
  std::vector<double> sums(net.tensors().size(), std::nan(""));
  for (const auto branch : {ActorCritic::Branch::kValue, ActorCritic::Branch::kPolicy}) {
    net.ForEachBranchLayer(branch, [&](std::size_t b, std::size_t e) { net.TensorSumSquares(g, b, e, sums); });
  }
  EXPECT_EQ(NormOfSums(sums), norm) << "by branch";
}

// The learner packs by parameter ranges cut at LayerCut, one range per thread: every cut is a layer start, the
// nearest one, and packing the ranges gives Pack's buffer whatever the cut (shared trunk or not).
TEST(ActorCriticTest, PackRangeOverLayerCutsGivesPacksBuffer) {
  for (const bool shared : {false, true}) {
    ActorCriticConfig cfg;
    cfg.shared_trunk = shared;
    if (shared) cfg.vf_widths = {};
    ActorCritic net(cfg, 3);
    std::vector<std::size_t> starts;
    for (const TensorSlot& t : net.tensors()) {
      if (t.name.ends_with(".weight")) starts.push_back(t.offset);
    }
    starts.push_back(net.num_params());
    for (std::size_t offset = 0; offset <= net.num_params(); offset += 97) {
      const std::size_t cut = net.LayerCut(offset);
      ASSERT_TRUE(std::find(starts.begin(), starts.end(), cut) != starts.end()) << offset;
      for (std::size_t s : starts) {
        const auto d = [offset](std::size_t c) { return c > offset ? c - offset : offset - c; };
        ASSERT_TRUE(d(cut) < d(s) || (d(cut) == d(s) && cut <= s)) << "offset " << offset << ": " << cut << " vs " << s;
      }
    }
    std::vector<float> whole(net.packed_size()), pieces(net.packed_size(), -1.0f);
    net.Pack(net.params().data(), whole.data());
    for (const int ranges : {1, 2, 3, 5, 40}) {
      std::fill(pieces.begin(), pieces.end(), -1.0f);
      std::size_t begin = 0;
      for (int r = 1; r <= ranges; ++r) {
        const std::size_t end = r == ranges ? net.num_params() : net.LayerCut(r * net.num_params() / ranges);
        net.PackRange(pieces.data(), begin, end);
        begin = end;
      }
      EXPECT_EQ(pieces, whole) << ranges << " ranges, shared trunk " << shared;
    }
  }
}

}  // namespace
}  // namespace gridppo::nn

namespace gridppo::nn {
namespace {

TEST(ActorCriticTest, ForwardAcceptsAStridedObservationBlock) {
  ActorCritic a(ActorCriticConfig{}, 8), b(ActorCriticConfig{}, 8);
  const Matrix big = testing::RandomMatrix(150, 6, 9);  // obs = rows 0..146 of a taller matrix
  const Matrix obs = big.topRows(147);
  const Matrix dl = testing::RandomMatrix(7, 6, 10), dv = testing::RandomMatrix(1, 6, 11);
  a.Forward(big.topRows(147));
  a.Backward(dl, dv);
  b.Forward(obs);
  b.Backward(dl, dv);
  EXPECT_TRUE(a.logits() == b.logits());
  EXPECT_TRUE(std::equal(a.grads().begin(), a.grads().end(), b.grads().begin()));
}

}  // namespace
}  // namespace gridppo::nn
