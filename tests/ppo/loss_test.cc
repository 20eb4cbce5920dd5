// PpoLoss against SB3 2.3.2's real PPO.train() minibatch step (reference/ppo_update.json: forward values, losses,
// gradients before/after clipping, grad norm, parameters after one Adam step), plus finite-difference checks of
// the whole policy+value loss and the clipping branches.
#include "ppo/loss.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "nn/adam.h"
#include "nn/clip_grad_norm.h"

namespace gridppo::ppo {
namespace {

nlohmann::json LoadJson(const std::string& name) {
  std::ifstream in(std::string(GRIDPPO_SHARED_DIR) + "/reference/" + name);
  if (!in) throw std::runtime_error("reference file " + name + " not found");
  return nlohmann::json::parse(in);
}

// Nested JSON arrays flattened in index order (row-major == our flat tensor layout). float32 values were written
// as exact float64 widenings, so the cast is exact.
void Flatten(const nlohmann::json& j, std::vector<double>& out) {
  if (j.is_array()) {
    for (const auto& x : j) Flatten(x, out);
  } else {
    out.push_back(j.get<double>());
  }
}
std::vector<double> Flat(const nlohmann::json& j) {
  std::vector<double> out;
  Flatten(j, out);
  return out;
}
std::vector<float> FlatF(const nlohmann::json& j) {
  const std::vector<double> d = Flat(j);
  return {d.begin(), d.end()};
}

// A list of {name, shape, values} in parameter order -> one flat vector in the network's layout.
std::vector<float> FlatParams(const nlohmann::json& list, const nn::ActorCritic& net) {
  std::vector<float> flat(net.num_params());
  EXPECT_EQ(list.size(), net.tensors().size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const nn::TensorSlot& t = net.tensors()[i];
    EXPECT_EQ(list[i]["name"].get<std::string>(), t.name);
    EXPECT_EQ(list[i]["shape"].get<std::vector<std::int64_t>>(), t.shape);
    const std::vector<float> v = FlatF(list[i]["values"]);
    EXPECT_EQ(v.size(), t.size);
    std::copy(v.begin(), v.end(), flat.begin() + static_cast<std::ptrdiff_t>(t.offset));
  }
  return flat;
}

// max |a - b| and the worst index.
template <typename A, typename B>
double MaxAbsDiff(const A& a, const B& b) {
  double m = 0;
  for (std::size_t i = 0; i < b.size(); ++i) m = std::max(m, std::fabs(static_cast<double>(a[i]) - b[i]));
  return m;
}

class PpoReferenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ref_ = LoadJson("ppo_update.json");
    net_ = std::make_unique<nn::ActorCritic>(nn::ActorCriticConfig{}, 0);
    const std::vector<float> p0 = FlatParams(ref_["params_initial"], *net_);
    std::copy(p0.begin(), p0.end(), net_->params().begin());
    const auto& mb = ref_["minibatch"];
    obs_ = nn::Matrix(147, 64);
    const std::vector<float> obs = FlatF(mb["obs"]);  // [64][147] row-major == column-major [147 x 64]
    ASSERT_EQ(obs.size(), 147u * 64u);
    std::copy(obs.begin(), obs.end(), obs_.data());
    for (const auto& a : mb["actions"]) actions_.push_back(a.get<std::int32_t>());
    old_log_prob_ = FlatF(mb["old_log_prob"]);
    old_values_ = FlatF(mb["old_values"]);
    advantages_ = FlatF(mb["advantages"]);
    returns_ = FlatF(mb["returns"]);
    const auto& c = ref_["config"];
    config_.clip_range = c["clip_range"].get<float>();
    ASSERT_TRUE(c["clip_range_vf"].is_null());
    config_.ent_coef = c["ent_coef"].get<float>();
    config_.vf_coef = c["vf_coef"].get<float>();
    config_.normalize_advantage = c["normalize_advantage"].get<bool>();
  }
  void CheckStepAgainstSb3(int shards);
  PpoMinibatch Minibatch() const {
    PpoMinibatch mb;
    new (&mb.obs) nn::ConstMatrixMap(obs_.data(), 147, 64);
    mb.actions = actions_;
    mb.old_log_prob = old_log_prob_;
    mb.old_values = old_values_;
    mb.advantages = advantages_;
    mb.returns = returns_;
    return mb;
  }

  nlohmann::json ref_;
  std::unique_ptr<nn::ActorCritic> net_;
  nn::Matrix obs_;
  std::vector<std::int32_t> actions_;
  std::vector<float> old_log_prob_, old_values_, advantages_, returns_;
  PpoLossConfig config_;
};

// Tolerances (float32 port vs torch float32; the file's float64 re-implementation deviates by ~4e-7 on forward
// values, 1.3e-7 on the loss, 2e-8 on clipped grads, 3e-8 on params):
//   forward values/logits/log_prob/entropy: 1e-6 abs;  losses: 1e-6 abs;  ratio/normalized adv: 1e-6 abs
//   grads before clipping: 1e-7 + 5e-6 * |g|;  grad norm: 2e-6 rel;  clipped grads: 3e-8 + 5e-6 * |g|
//   params after Adam: 2e-8 abs (~1 ulp of |p| in [0.125, 0.25); the update itself is ~1e-4 * sign(g))
// The whole step with the minibatch split into `shards` column blocks. Every tolerance is the same for any shard
// count but the last: Adam's first step divides by |g| + 1e-5, so for the parameters whose gradient is far below
// 1e-5 it passes a gradient's rounding on about 10x; 2 shards land 3e-8 (1.5 ulp at |p| ~ 0.2) from torch there, so
// the sharded steps are held to 2 ulp (4e-8) instead of 1.
void PpoReferenceTest::CheckStepAgainstSb3(int shards) {
  config_.shards = shards;
  PpoLoss loss(config_, 64);
  const PpoLossStats st = loss.Compute(*net_, Minibatch());
  const auto& fwd = ref_["forward"];
  // The sharded forward passes ran in the loss's own workspaces; the network's one sees the same columns.
  net_->Forward(obs_);

  const double dv = MaxAbsDiff(net_->values().row(0), Flat(fwd["values"]));
  const std::vector<double> ref_logits = Flat(fwd["logits"]);  // [64][7] row-major == our [7 x 64]
  const double dz = MaxAbsDiff(net_->logits().reshaped(), ref_logits);
  const double dlp = MaxAbsDiff(loss.log_prob(), Flat(fwd["log_prob"]));
  const double dent = MaxAbsDiff(loss.entropy(), Flat(fwd["entropy"]));
  const double dratio = MaxAbsDiff(loss.ratio(), Flat(fwd["ratio"]));
  const double dadv = MaxAbsDiff(loss.advantages(), Flat(fwd["advantages_normalized"]));
  std::cout << "max |dev| values " << dv << " logits " << dz << " log_prob " << dlp << " entropy " << dent
            << " ratio " << dratio << " adv " << dadv << "\n";
  EXPECT_LT(dv, 1e-6);
  EXPECT_LT(dz, 1e-6);
  EXPECT_LT(dlp, 1e-6);
  EXPECT_LT(dent, 1e-6);
  EXPECT_LT(dratio, 1e-6);
  EXPECT_LT(dadv, 1e-6);
  EXPECT_NEAR(loss.advantages_mean(), fwd["advantages_mean"].get<double>(), 1e-7);
  EXPECT_NEAR(loss.advantages_std(), fwd["advantages_std_unbiased"].get<double>(), 1e-6);

  const auto& l = ref_["losses"];
  std::cout << "losses: policy " << st.policy_loss - l["policy_loss"].get<double>() << " value "
            << st.value_loss - l["value_loss"].get<double>() << " entropy "
            << st.entropy_loss - l["entropy_loss"].get<double>() << " total " << st.loss - l["loss"].get<double>()
            << " kl " << st.approx_kl - l["approx_kl"].get<double>() << "\n";
  EXPECT_NEAR(st.policy_loss, l["policy_loss"].get<double>(), 1e-6);
  EXPECT_NEAR(st.value_loss, l["value_loss"].get<double>(), 1e-6);
  EXPECT_NEAR(st.entropy_loss, l["entropy_loss"].get<double>(), 1e-6);
  EXPECT_NEAR(st.loss, l["loss"].get<double>(), 1e-6);
  EXPECT_NEAR(st.approx_kl, l["approx_kl"].get<double>(), 1e-7);
  EXPECT_EQ(st.clip_fraction, l["clip_fraction"].get<float>());

  // Gradients of the total loss, tensor by tensor.
  const std::vector<float> g_ref = FlatParams(ref_["grads_before_clipping"], *net_);
  double worst = 0;
  for (std::size_t i = 0; i < g_ref.size(); ++i) {
    const double d = std::fabs(static_cast<double>(net_->grads()[i]) - g_ref[i]);
    worst = std::max(worst, d / (1e-7 + 5e-6 * std::fabs(g_ref[i])));
  }
  std::cout << "grads before clipping: worst error / tolerance = " << worst << "\n";
  EXPECT_LE(worst, 1.0);

  const float norm = nn::ClipGradNorm(net_->grads(), 0.5f);
  const double ref_norm = ref_["grad_norm_before_clipping"].get<double>();
  std::cout << "grad norm rel dev " << (norm - ref_norm) / ref_norm << "\n";
  EXPECT_NEAR(norm, ref_norm, 2e-6 * ref_norm);
  const std::vector<float> gc_ref = FlatParams(ref_["grads_after_clipping"], *net_);
  worst = 0;
  for (std::size_t i = 0; i < gc_ref.size(); ++i) {
    const double d = std::fabs(static_cast<double>(net_->grads()[i]) - gc_ref[i]);
    worst = std::max(worst, d / (3e-8 + 5e-6 * std::fabs(gc_ref[i])));
  }
  std::cout << "grads after clipping: worst error / tolerance = " << worst << "\n";
  EXPECT_LE(worst, 1.0);

  nn::Adam adam(net_->num_params(), {0.9, 0.999, ref_["config"]["optimizer"]["eps"].get<double>()});
  adam.Step(net_->params(), net_->grads(), ref_["config"]["optimizer"]["lr"].get<double>());
  const std::vector<float> p_ref = FlatParams(ref_["params_after_adam_step"], *net_);
  double dp = 0;
  for (std::size_t i = 0; i < p_ref.size(); ++i) {
    const double d = std::fabs(static_cast<double>(net_->params()[i]) - p_ref[i]);
    dp = std::max(dp, d / (shards == 1 ? 2e-8 : 4e-8));
  }
  int sign_flips = 0;
  const std::vector<float> p0 = FlatParams(ref_["params_initial"], *net_);
  for (std::size_t i = 0; i < p_ref.size(); ++i) {
    if ((net_->params()[i] - p0[i]) * (p_ref[i] - p0[i]) < 0) ++sign_flips;
  }
  std::cout << "params after Adam: worst error / tolerance = " << dp << ", update sign flips " << sign_flips << "\n";
  EXPECT_LE(dp, 1.0);
  EXPECT_EQ(sign_flips, 0);
}

TEST_F(PpoReferenceTest, MinibatchStepMatchesSb3) { CheckStepAgainstSb3(1); }
TEST_F(PpoReferenceTest, MinibatchStepMatchesSb3WithTwoShards) { CheckStepAgainstSb3(2); }
// 64 columns in 3 shards: 21, 21 and 22.
TEST_F(PpoReferenceTest, MinibatchStepMatchesSb3WithThreeUnevenShards) { CheckStepAgainstSb3(3); }

TEST_F(PpoReferenceTest, ConfigInReferenceIsWhatTheTestAssumes) {
  EXPECT_EQ(ref_["config"]["optimizer"]["eps"].get<double>(), 1e-5);
  EXPECT_EQ(ref_["config"]["optimizer"]["lr"].get<double>(), 1e-4);
  EXPECT_EQ(ref_["config"]["max_grad_norm"].get<double>(), 0.5);
}

// --- Finite-difference checks on a small network -------------------------------------------------------------

struct SmallProblem {
  nn::ActorCriticConfig cfg;
  std::unique_ptr<nn::ActorCritic> net;
  nn::Matrix obs;
  std::vector<std::int32_t> actions;
  std::vector<float> old_log_prob, old_values, advantages, returns;
  PpoMinibatch Minibatch() const {
    PpoMinibatch mb;
    new (&mb.obs) nn::ConstMatrixMap(obs.data(), obs.rows(), obs.cols());
    mb.actions = actions;
    mb.old_log_prob = old_log_prob;
    mb.old_values = old_values;
    mb.advantages = advantages;
    mb.returns = returns;
    return mb;
  }
};

SmallProblem MakeProblem(int b, std::uint32_t seed) {
  SmallProblem p;
  p.cfg.obs_dim = 10;
  p.cfg.n_actions = 5;
  p.cfg.pi_widths = {8, 6};
  p.cfg.vf_widths = {7};
  p.cfg.init = nn::Init::kDefault;
  p.net = std::make_unique<nn::ActorCritic>(p.cfg, seed);
  std::mt19937 gen(seed);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  p.obs = nn::Matrix(10, b);
  for (Eigen::Index i = 0; i < p.obs.size(); ++i) p.obs.data()[i] = n01(gen);
  // Current log-probs, then old ones shifted so that ratios spread over both sides of the clip range.
  p.net->Forward(p.obs);
  nn::Matrix logp(5, b);
  for (int i = 0; i < b; ++i) {
    p.actions.push_back(static_cast<std::int32_t>(gen() % 5));
    const auto col = p.net->logits().col(i);
    const float lse = std::log(col.array().exp().sum());
    const float lp = col(p.actions.back()) - lse;
    p.old_log_prob.push_back(lp + 0.6f * n01(gen));
    p.old_values.push_back(p.net->values()(0, i) + 0.5f * n01(gen));
    p.advantages.push_back(0.3f + n01(gen));
    p.returns.push_back(p.old_values.back() + p.advantages.back());
  }
  return p;
}

void CheckLossGradient(const PpoLossConfig& config, std::uint32_t seed) {
  SmallProblem p = MakeProblem(12, seed);
  PpoLoss loss(config);
  const PpoMinibatch mb = p.Minibatch();
  const PpoLossStats st0 = loss.Compute(*p.net, mb);
  ASSERT_GT(st0.clip_fraction, 0.0f);  // both branches of min() are exercised
  ASSERT_LT(st0.clip_fraction, 1.0f);
  const std::vector<float> grads(p.net->grads().begin(), p.net->grads().end());
  int failures = 0;
  const float h = 1e-3f;
  for (std::size_t i = 0; i < grads.size(); ++i) {
    float& x = p.net->params()[i];
    const float saved = x;
    x = saved + h;
    const PpoLossStats sp = loss.Compute(*p.net, mb);
    x = saved - h;
    const PpoLossStats sm = loss.Compute(*p.net, mb);
    x = saved;
    // A perturbation that moves a ratio across a clip boundary makes the loss non-differentiable there; such
    // entries are rare and reported by the clip fraction changing.
    if (sp.clip_fraction != st0.clip_fraction || sm.clip_fraction != st0.clip_fraction) continue;
    const double fd = (static_cast<double>(sp.loss) - sm.loss) / (2.0 * h);
    if (std::fabs(fd - grads[i]) > 3e-4 + 5e-3 * std::fabs(grads[i]) && failures++ < 5) {
      ADD_FAILURE() << "param " << i << ": finite difference " << fd << " vs analytic " << grads[i];
    }
  }
  EXPECT_EQ(failures, 0);
}

TEST(PpoLossTest, GradientMatchesFiniteDifferences) {
  PpoLossConfig c;
  c.ent_coef = 0.05f;
  CheckLossGradient(c, 3);
}

TEST(PpoLossTest, GradientMatchesFiniteDifferencesWithValueClippingAndRawAdvantages) {
  PpoLossConfig c;
  c.ent_coef = 0.02f;
  c.clip_range_vf = 0.3f;
  c.normalize_advantage = false;
  CheckLossGradient(c, 4);
}

TEST(PpoLossTest, ValueClippingLimitsTheValueChange) {
  SmallProblem p = MakeProblem(4, 9);
  PpoLossConfig c;
  c.clip_range_vf = 0.1f;
  PpoLoss loss(c);
  const PpoLossStats st = loss.Compute(*p.net, p.Minibatch());
  p.net->Forward(p.obs);  // the values the loss saw, in the network's own workspace
  double expect = 0;
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double v = p.net->values()(0, i);
    const double vp = p.old_values[k] + std::clamp(v - p.old_values[k], -0.1, 0.1);
    expect += (p.returns[k] - vp) * (p.returns[k] - vp) / 4;
  }
  EXPECT_NEAR(st.value_loss, expect, 1e-5);
}

TEST(PpoLossTest, SingleSampleSkipsAdvantageNormalization) {
  SmallProblem p = MakeProblem(1, 5);
  PpoLoss loss(PpoLossConfig{});
  loss.Compute(*p.net, p.Minibatch());
  EXPECT_EQ(loss.advantages()[0], p.advantages[0]);  // SB3: only if len(advantages) > 1
}

TEST(PpoLossTest, GradientMatchesFiniteDifferencesWithShards) {
  PpoLossConfig c;
  c.ent_coef = 0.05f;
  c.shards = 5;  // 12 columns: 2, 2, 3, 2, 3
  CheckLossGradient(c, 6);
}

// Shards change only the order in which the minibatch's per-column gradient terms are added: every per-sample value
// is bitwise the one of the unsharded pass, the statistics agree to float rounding and the gradients to a tight
// relative tolerance.
TEST(PpoLossTest, ShardedStepAgreesWithOneShard) {
  for (const int b : {64, 61}) {
    SmallProblem p = MakeProblem(b, 8);
    PpoLossConfig one_cfg;
    one_cfg.ent_coef = 0.01f;
    PpoLoss one(one_cfg);
    const PpoLossStats st1 = one.Compute(*p.net, p.Minibatch());
    const std::vector<float> g1(p.net->grads().begin(), p.net->grads().end());
    for (const int shards : {2, 3, 4, 7}) {
      PpoLossConfig cfg = one_cfg;
      cfg.shards = shards;
      PpoLoss sharded(cfg);
      const PpoLossStats st = sharded.Compute(*p.net, p.Minibatch());
      const std::string where = "batch " + std::to_string(b) + ", " + std::to_string(shards) + " shards";
      for (int i = 0; i < b; ++i) {
        const auto k = static_cast<std::size_t>(i);
        ASSERT_EQ(sharded.log_prob()[k], one.log_prob()[k]) << where;
        ASSERT_EQ(sharded.ratio()[k], one.ratio()[k]) << where;
        ASSERT_EQ(sharded.entropy()[k], one.entropy()[k]) << where;
      }
      EXPECT_NEAR(st.loss, st1.loss, 1e-6 * std::fabs(st1.loss)) << where;
      EXPECT_NEAR(st.policy_loss, st1.policy_loss, 1e-6) << where;
      EXPECT_NEAR(st.value_loss, st1.value_loss, 1e-6 * st1.value_loss) << where;
      EXPECT_NEAR(st.approx_kl, st1.approx_kl, 1e-7) << where;
      EXPECT_EQ(st.clip_fraction, st1.clip_fraction) << where;
      // A sum's rounding scales with its terms, not its result: an entry that cancels to near 0 is compared on the
      // scale of the whole gradient.
      double g_norm = 0, d_norm = 0, worst = 0, g_max = 0;
      for (float x : g1) g_max = std::max(g_max, std::fabs(static_cast<double>(x)));
      for (std::size_t i = 0; i < g1.size(); ++i) {
        const double d = static_cast<double>(p.net->grads()[i]) - g1[i];
        g_norm += static_cast<double>(g1[i]) * g1[i];
        d_norm += d * d;
        worst = std::max(worst, std::fabs(d) / (1e-6 * g_max + 1e-5 * std::fabs(g1[i])));
      }
      EXPECT_LT(std::sqrt(d_norm / g_norm), 1e-6) << where;
      EXPECT_LE(worst, 1.0) << where;
    }
  }
}

TEST(PpoLossTest, ShardComputedAloneIsThatShardsShareOfTheGradient) {
  // What a caller running a subset of the shards does: NormalizeAdvantages, ComputeShard, then the sum in order.
  SmallProblem p = MakeProblem(20, 10);
  PpoLossConfig cfg;
  cfg.shards = 3;
  PpoLoss whole(cfg), parts(cfg);
  const PpoLossStats st = whole.Compute(*p.net, p.Minibatch());
  const std::vector<float> g(p.net->grads().begin(), p.net->grads().end());
  parts.Reserve(*p.net, 20);
  parts.NormalizeAdvantages(p.Minibatch());
  const nn::PackedParams packed = p.net->PackParams();
  std::vector<PpoShardSums> sums;
  std::vector<float> total(g.size(), 0.0f);
  nn::Vector shard(static_cast<Eigen::Index>(g.size()));  // aligned, as ComputeShard asks
  for (int s = 0; s < 3; ++s) {
    sums.push_back(parts.ComputeShard(*p.net, packed, p.Minibatch(), s, {shard.data(), g.size()}));
    for (std::size_t i = 0; i < g.size(); ++i) total[i] = s == 0 ? shard[i] : total[i] + shard[i];
  }
  EXPECT_EQ(total, g);
  const PpoLossStats st_parts = parts.Combine(sums);
  EXPECT_EQ(st_parts.loss, st.loss);
  EXPECT_EQ(st_parts.clip_fraction, st.clip_fraction);
  EXPECT_EQ(PpoLoss::ShardColumns(20, 3, 0), std::make_pair(0, 6));
  EXPECT_EQ(PpoLoss::ShardColumns(20, 3, 1), std::make_pair(6, 13));
  EXPECT_EQ(PpoLoss::ShardColumns(20, 3, 2), std::make_pair(13, 20));
}

TEST(PpoLossTest, AMinibatchSmallerThanTheShardsRunsOneColumnPerShard) {
  SmallProblem p = MakeProblem(4, 2);
  PpoLossConfig one_cfg, cfg;
  cfg.shards = 5;
  PpoLoss one(one_cfg), loss(cfg);
  one.Compute(*p.net, p.Minibatch());
  const std::vector<float> g1(p.net->grads().begin(), p.net->grads().end());
  loss.Compute(*p.net, p.Minibatch());
  EXPECT_EQ(loss.active_shards(), 4);
  for (std::size_t i = 0; i < g1.size(); ++i) {
    ASSERT_NEAR(p.net->grads()[i], g1[i], 1e-6 + 1e-5 * std::fabs(g1[i])) << "param " << i;
  }
  cfg.shards = 0;
  try {
    PpoLoss bad(cfg);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ppo.shards must be >= 1 (got 0)");
  }
}

// The learner's optimizer step split by ForEachParamRange (Adam with the clip coefficient and the packing on the
// loss's threads, each on its range: the two branches with one shard, the shards' ranges with more) gives the serial
// step's parameters, Adam state and packed copy bit for bit, for any shard count; the loss's norm, from the tensors'
// sums of squares taken on the threads, is ActorCritic::GradNorm's exactly.
TEST(PpoLossTest, ParamRangeStepGivesTheSerialStepsBits) {
  for (const int shards : {1, 2, 3, 7}) {
    SmallProblem p = MakeProblem(64, 11);
    nn::ActorCritic twin(p.cfg, 11);
    PpoLossConfig cfg;
    cfg.shards = shards;
    PpoLoss loss(cfg), twin_loss(cfg);
    nn::Adam adam(p.net->num_params()), twin_adam(twin.num_params());
    std::vector<float> serial_packed(p.net->packed_size());
    for (int step = 0; step < 3; ++step) {
      loss.Compute(*p.net, p.Minibatch());
      const std::vector<float> unclipped(p.net->grads().begin(), p.net->grads().end());
      const float norm = nn::ClipGradNorm(p.net->grads(), 0.01f);
      adam.Step(p.net->params(), p.net->grads(), 1e-3);
      p.net->Pack(p.net->params().data(), serial_packed.data());

      step == 0 ? twin_loss.Compute(twin, p.Minibatch()) : twin_loss.Compute(twin, p.Minibatch(), twin.PackedCurrent());
      const std::string where = std::to_string(shards) + " shards, step " + std::to_string(step);
      // The loss's norm is the net's per-tensor one, whatever thread took which tensor's sum; the flat-order
      // nn::GradNorm agrees to float rounding.
      EXPECT_EQ(twin_loss.grad_norm(), twin.GradNorm(unclipped)) << where;
      EXPECT_NEAR(twin_loss.grad_norm(), norm, 1e-6 * norm) << where;
      const float coef = nn::ClipCoef(norm, 0.01f);  // the serial step's, so the comparison below is of the split
      const nn::AdamStepScalars k = twin_adam.BeginStep(1e-3);
      float* packed = twin.packed_buffer();
      twin_loss.ForEachParamRange(twin, [&](int, std::size_t begin, std::size_t end) {
        twin_adam.StepRange(k, twin.params(), twin.grads(), begin, end, coef);
        twin.PackRange(packed, begin, end);
      });
      // Both losses add the same shards in the same order (with one shard, the twin runs the net's two branches),
      // so the gradients agree bit for bit, and so must everything the split step makes from them.
      ASSERT_EQ(twin_loss.ran_branches(), shards == 1) << where;
      ASSERT_TRUE(std::equal(unclipped.begin(), unclipped.end(), twin.grads().begin())) << where;
      ASSERT_TRUE(std::equal(p.net->params().begin(), p.net->params().end(), twin.params().begin())) << where;
      ASSERT_TRUE(std::equal(serial_packed.begin(), serial_packed.end(), twin.PackedCurrent().data)) << where;
      ASSERT_TRUE(std::equal(adam.exp_avg_sq().begin(), adam.exp_avg_sq().end(), twin_adam.exp_avg_sq().begin()))
          << where;
    }
  }
}

}  // namespace
}  // namespace gridppo::ppo
