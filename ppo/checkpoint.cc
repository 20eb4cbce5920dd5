// Learner <-> safetensors: every state tensor written by SaveCheckpoint is read back by LoadCheckpoint.
#include "ppo/checkpoint.h"

#include <cstring>

#include "nn/parameter_io.h"
#include "nn/safetensors.h"

namespace gridppo::ppo {
namespace {

using nn::TensorToWrite;
using Shape = std::vector<std::int64_t>;

std::int64_t I(size_t n) { return static_cast<std::int64_t>(n); }

}  // namespace

void SaveCheckpoint(const std::string& path, Learner& learner) {
  const Config& cfg = learner.config();
  nn::ActorCritic& net = learner.net();
  std::vector<TensorToWrite> t = nn::LayoutTensors(net, net.params());
  for (auto& x : nn::LayoutTensors(net, learner.adam().exp_avg(), "adam.exp_avg.")) t.push_back(std::move(x));
  for (auto& x : nn::LayoutTensors(net, learner.adam().exp_avg_sq(), "adam.exp_avg_sq.")) t.push_back(std::move(x));
  const std::int64_t adam_step = learner.adam().step();
  t.push_back(TensorToWrite::Of<std::int64_t>("adam.step", {1}, std::span<const std::int64_t>(&adam_step, 1)));

  const VecNormalizeState vn = learner.vecnorm().ExportState();
  t.push_back(TensorToWrite::Of<double>("vecnorm.obs_mean", {I(vn.obs_mean.size())}, vn.obs_mean));
  t.push_back(TensorToWrite::Of<double>("vecnorm.obs_var", {I(vn.obs_var.size())}, vn.obs_var));
  t.push_back(TensorToWrite::Of<double>("vecnorm.obs_count", {1}, std::span<const double>(&vn.obs_count, 1)));
  t.push_back(TensorToWrite::Of<double>("vecnorm.ret_mean", {1}, std::span<const double>(&vn.ret_mean, 1)));
  t.push_back(TensorToWrite::Of<double>("vecnorm.ret_var", {1}, std::span<const double>(&vn.ret_var, 1)));
  t.push_back(TensorToWrite::Of<double>("vecnorm.ret_count", {1}, std::span<const double>(&vn.ret_count, 1)));
  t.push_back(TensorToWrite::Of<double>("vecnorm.returns", {I(vn.returns.size())}, vn.returns));

  std::vector<engine::StateColumn> cols = learner.rollout().env().StateColumns();
  for (const auto& c : cols) {
    t.push_back({"env." + std::string(c.name), nn::DType::kU8, {I(c.bytes.size())}, c.bytes.data()});
  }
  SyncRollout& ro = learner.rollout();
  const int n_envs = cfg.env.n_envs, obs = cfg.env.ObsSize();
  t.push_back(TensorToWrite::Of<float>("rollout.obs", {n_envs, obs}, ro.current_obs()));
  t.push_back(TensorToWrite::Of<std::uint8_t>("rollout.episode_starts", {n_envs}, ro.episode_starts()));
  const std::int64_t vsteps = ro.vector_steps();
  t.push_back(TensorToWrite::Of<std::int64_t>("rollout.vector_steps", {1}, std::span<const std::int64_t>(&vsteps, 1)));
  const std::int64_t counters[3] = {learner.update(), learner.num_timesteps(), learner.n_gradient_epochs()};
  t.push_back(TensorToWrite::Of<std::int64_t>("learner.counters", {3}, std::span<const std::int64_t>(counters, 3)));

  const std::vector<double> ep_r(learner.episodes().returns().begin(), learner.episodes().returns().end());
  const std::vector<std::int32_t> ep_l(learner.episodes().lengths().begin(), learner.episodes().lengths().end());
  t.push_back(TensorToWrite::Of<double>("episodes.returns", {I(ep_r.size())}, ep_r));
  t.push_back(TensorToWrite::Of<std::int32_t>("episodes.lengths", {I(ep_l.size())}, ep_l));

  const RunningMeanStd& rs = learner.reward_scaler().rms();
  const double rs_state[3] = {rs.mean()[0], rs.var()[0], rs.count()};
  t.push_back(TensorToWrite::Of<double>("oppo.reward_rms", {3}, std::span<const double>(rs_state, 3)));
  t.push_back(TensorToWrite::Of<float>("oppo.q_reward", {n_envs}, learner.q_reward_state()));
  std::vector<double> inverse;
  if (EllipticalBonus* b = ro.bonus()) {
    for (int s = 0; s < b->slots(); ++s) inverse.insert(inverse.end(), b->inverse(s).data(), b->inverse(s).data() + b->inverse(s).size());
    t.push_back(TensorToWrite::Of<double>("oppo.bonus_inverse", {b->slots(), b->dim(), b->dim()}, inverse));
  }

  nn::WriteSafetensors(path, t,
                       {{"config", ToToml(cfg)}, {"policy", nn::ToJson(net.config())}, {"gridppo", kCheckpointFormat}});
}

namespace {
nn::SafetensorsFile ReadCheckpointFile(const std::string& path) {
  nn::SafetensorsFile f = nn::SafetensorsFile::Read(path);
  auto it = f.metadata().find("gridppo");
  if (it == f.metadata().end() || it->second != kCheckpointFormat) {
    throw nn::CheckpointError(path + ": not a gridppo learner checkpoint (metadata 'gridppo' is " +
                              (it == f.metadata().end() ? std::string("missing") : "'" + it->second + "'") +
                              ", expected '" + kCheckpointFormat + "')");
  }
  if (!f.metadata().count("config")) throw nn::CheckpointError(path + ": metadata 'config' is missing");
  return f;
}
}  // namespace

Config CheckpointConfig(const std::string& path) {
  nn::SafetensorsFile f = ReadCheckpointFile(path);
  Config cfg;
  ApplyToml(cfg, f.metadata().at("config"), path + " (metadata 'config')");
  Validate(cfg);
  return cfg;
}

void LoadCheckpoint(const std::string& path, Learner& learner) {
  nn::SafetensorsFile f = ReadCheckpointFile(path);
  const Config& cfg = learner.config();
  nn::ActorCritic& net = learner.net();
  const size_t n = net.num_params();
  std::vector<float> params(n), m(n), v(n);
  nn::ReadLayoutTensors(f, net, params);
  nn::ReadLayoutTensors(f, net, m, "adam.exp_avg.");
  nn::ReadLayoutTensors(f, net, v, "adam.exp_avg_sq.");
  const Shape one{1};
  const std::int64_t adam_step = f.Get<std::int64_t>("adam.step", &one)[0];

  const int n_envs = cfg.env.n_envs, obs = cfg.env.ObsSize();
  const Shape obs_shape{obs}, env_shape{n_envs}, three{3};
  VecNormalizeState vn;
  vn.obs_mean = f.Get<double>("vecnorm.obs_mean", &obs_shape);
  vn.obs_var = f.Get<double>("vecnorm.obs_var", &obs_shape);
  vn.obs_count = f.Get<double>("vecnorm.obs_count", &one)[0];
  vn.ret_mean = f.Get<double>("vecnorm.ret_mean", &one)[0];
  vn.ret_var = f.Get<double>("vecnorm.ret_var", &one)[0];
  vn.ret_count = f.Get<double>("vecnorm.ret_count", &one)[0];
  vn.returns = f.Get<double>("vecnorm.returns", &env_shape);

  SyncRollout& ro = learner.rollout();
  std::vector<engine::StateColumn> cols = ro.env().StateColumns();
  std::vector<std::vector<std::uint8_t>> col_bytes;
  for (const auto& c : cols) {
    const Shape s{I(c.bytes.size())};
    col_bytes.push_back(f.Get<std::uint8_t>("env." + std::string(c.name), &s));
  }
  const Shape obs2{n_envs, obs};
  std::vector<float> cur_obs = f.Get<float>("rollout.obs", &obs2);
  std::vector<std::uint8_t> starts = f.Get<std::uint8_t>("rollout.episode_starts", &env_shape);
  const std::int64_t vsteps = f.Get<std::int64_t>("rollout.vector_steps", &one)[0];
  const std::vector<std::int64_t> counters = f.Get<std::int64_t>("learner.counters", &three);
  const std::vector<double> ep_r = f.Get<double>("episodes.returns");
  const std::vector<std::int32_t> ep_l = f.Get<std::int32_t>("episodes.lengths");
  const Shape three_d{3};
  const std::vector<double> rs_state = f.Get<double>("oppo.reward_rms", &three_d);
  std::vector<float> q = f.Get<float>("oppo.q_reward", &env_shape);
  std::vector<double> inverse;
  EllipticalBonus* bonus = ro.bonus();
  if (bonus != nullptr) {
    const Shape inv_shape{bonus->slots(), bonus->dim(), bonus->dim()};
    inverse = f.Get<double>("oppo.bonus_inverse", &inv_shape);
  }
  if (ep_r.size() != ep_l.size() || ep_r.size() > EpisodeInfoBuffer::kCapacity) {
    throw nn::CheckpointError(path + ": episodes.returns and episodes.lengths disagree in size");
  }

  // Everything was read and checked; only now is the learner touched.
  std::copy(params.begin(), params.end(), net.params().begin());
  learner.adam().SetState(adam_step, m, v);
  learner.vecnorm().ImportState(vn);
  for (size_t i = 0; i < cols.size(); ++i) std::memcpy(cols[i].bytes.data(), col_bytes[i].data(), col_bytes[i].size());
  std::copy(cur_obs.begin(), cur_obs.end(), ro.current_obs().begin());
  std::copy(starts.begin(), starts.end(), ro.episode_starts().begin());
  ro.set_vector_steps(vsteps);
  learner.episodes().Clear();
  for (size_t i = 0; i < ep_r.size(); ++i) learner.episodes().Add(ep_r[i], ep_l[i]);
  learner.reward_scaler().mutable_rms().SetState(std::span<const double>(&rs_state[0], 1),
                                                 std::span<const double>(&rs_state[1], 1), rs_state[2]);
  std::copy(q.begin(), q.end(), learner.q_reward_state().begin());
  if (bonus != nullptr) {
    const size_t per = static_cast<size_t>(bonus->dim()) * bonus->dim();
    for (int s = 0; s < bonus->slots(); ++s) {
      std::copy_n(inverse.data() + s * per, per, bonus->mutable_inverse(s).data());
    }
  }
  learner.RestoreCounters(counters[0], counters[1], counters[2]);
}

}  // namespace gridppo::ppo
