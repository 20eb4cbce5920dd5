// The config key registry: each entry binds a dotted key to a Config field through two template accessors.
#include "ppo/config_keys.h"

#include <algorithm>
#include <charconv>
#include <limits>
#include <type_traits>

namespace gridppo::ppo {
namespace {

template <typename T>
KeyValue ToKeyValue(const T& field) {
  if constexpr (std::is_same_v<T, bool>) {
    return field;
  } else if constexpr (std::is_enum_v<T>) {
    return static_cast<std::int64_t>(field);
  } else if constexpr (std::is_integral_v<T>) {
    return static_cast<std::int64_t>(field);
  } else if constexpr (std::is_floating_point_v<T>) {
    return static_cast<double>(field);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return field;
  } else {
    static_assert(std::is_same_v<T, std::vector<int>>);
    return std::vector<std::int64_t>(field.begin(), field.end());
  }
}

// The value was range-checked against KeySpec (including the field's own limits) before it gets here.
template <typename T>
void FromKeyValue(const KeyValue& v, T& field) {
  if constexpr (std::is_same_v<T, bool>) {
    field = std::get<bool>(v);
  } else if constexpr (std::is_enum_v<T> || std::is_integral_v<T>) {
    field = static_cast<T>(std::get<std::int64_t>(v));
  } else if constexpr (std::is_floating_point_v<T>) {
    field = static_cast<T>(std::get<double>(v));
  } else if constexpr (std::is_same_v<T, std::string>) {
    field = std::get<std::string>(v);
  } else {
    const auto& list = std::get<std::vector<std::int64_t>>(v);
    field.assign(list.begin(), list.end());
  }
}

template <auto Section, auto Member>
KeyValue Get(const Config& c) {
  return ToKeyValue((c.*Section).*Member);
}

template <auto Section, auto Member>
void Set(Config& c, const KeyValue& v) {
  FromKeyValue(v, (c.*Section).*Member);
}

template <auto Section, auto Member>
KeySpec Key(std::string_view key, std::string_view doc, std::optional<Bound> lo = std::nullopt,
            std::optional<Bound> hi = std::nullopt, std::vector<std::string_view> choices = {}) {
  using T = std::remove_cvref_t<decltype(std::declval<Config&>().*Section.*Member)>;
  KeySpec spec{key, KeyType::kBool, doc, lo, hi, std::move(choices), 0, 0, &Get<Section, Member>, &Set<Section, Member>};
  if constexpr (std::is_same_v<T, bool>) {
    spec.type = KeyType::kBool;
  } else if constexpr (std::is_enum_v<T>) {
    spec.type = KeyType::kEnum;
  } else if constexpr (std::is_integral_v<T>) {
    spec.type = KeyType::kInt;
    spec.type_min = std::numeric_limits<T>::min();
    spec.type_max = std::numeric_limits<T>::max();
  } else if constexpr (std::is_floating_point_v<T>) {
    spec.type = KeyType::kFloat;
  } else if constexpr (std::is_same_v<T, std::string>) {
    spec.type = KeyType::kString;
  } else {
    static_assert(std::is_same_v<T, std::vector<int>>);
    spec.type = KeyType::kIntList;
    spec.type_min = std::numeric_limits<int>::min();
    spec.type_max = std::numeric_limits<int>::max();
  }
  return spec;
}

// In engine::Task order, so a choice's index is the enum value.
std::vector<std::string_view> TaskChoices() {
  std::vector<std::string_view> names;
  for (const engine::TaskSpec& t : engine::kTaskSpecs) names.push_back(t.name);
  return names;
}

KeySpec ListedBy(KeySpec spec, std::string_view where) {
  spec.choices_listed_by = where;
  return spec;
}

constexpr Bound Ge(double v) { return {v, true}; }
constexpr Bound Gt(double v) { return {v, false}; }
constexpr Bound Le(double v) { return {v, true}; }

std::vector<KeySpec> BuildRegistry() {
  using C = Config;
  using E = EnvSection;
  using P = PpoSection;
  using N = NormConfig;
  using Po = PolicySection;
  using Nn = NnSection;
  using O = OppoSection;
  using R = RunSection;
  constexpr double kMinSize = engine::EnvConfig::kMinSize, kMaxSize = engine::EnvConfig::kMaxSize;
  constexpr double kMinView = engine::EnvConfig::kMinViewSize, kMaxView = engine::EnvConfig::kMaxViewSize;
  return {
      // env: the task (engine::EnvConfig) and how many copies step in parallel.
      Key<&C::env, &E::size>("env.size", "grid side including the border walls", Ge(kMinSize), Le(kMaxSize)),
      Key<&C::env, &E::wall_prob>("env.wall_prob", "probability that an inner cell (not start or goal) is a wall",
                                  Ge(0), Le(1)),
      Key<&C::env, &E::max_steps>("env.max_steps", "episode step limit (truncation); 0 means 4 * size * size", Ge(0)),
      Key<&C::env, &E::view_size>("env.view_size", "side of the agent's egocentric view (odd)", Ge(kMinView),
                                  Le(kMaxView)),
      Key<&C::env, &E::see_through_walls>("env.see_through_walls",
                                          "walls do not occlude the view (false: Minigrid's process_vis occlusion)"),
      Key<&C::env, &E::ensure_solvable>("env.ensure_solvable", "redraw layouts whose goal cannot be reached"),
      ListedBy(Key<&C::env, &E::task>("env.task",
                                      "Minigrid's registered env id (any MiniGrid-* id of Minigrid 2.3.1), or the "
                                      "study's RobotToExit (the default); a Minigrid task fixes its grid, occlusion "
                                      "and (when max_steps is 0) the step limit",
                                      std::nullopt, std::nullopt, TaskChoices()),
               "task ids that `gridppo tasks` lists (gridppo.tasks() in Python)"),
      Key<&C::env, &E::mission_obs>("env.mission_obs",
                                    "append the mission's 4 integers (its target's type and colour, ...) to every obs, "
                                    "so the network sees what the episode asks for"),
      Key<&C::env, &E::n_envs>("env.n_envs", "environments stepped in parallel per rollout", Ge(1), Le(65536)),
      // ppo: SB3 PPO hyperparameters.
      Key<&C::ppo, &P::n_steps>("ppo.n_steps", "steps per env per rollout", Ge(1), Le(1 << 24)),
      Key<&C::ppo, &P::batch_size>("ppo.batch_size", "minibatch size of the update epochs", Ge(1)),
      Key<&C::ppo, &P::n_epochs>("ppo.n_epochs", "passes over the update's data, each in a fresh random order", Ge(1),
                                 Le(10000)),
      Key<&C::ppo, &P::lr>("ppo.lr", "initial Adam learning rate (lr0 of the schedule)", Gt(0)),
      Key<&C::ppo, &P::lr_schedule>("ppo.lr_schedule",
                                    "lr(p), p = 1 - timesteps/total: constant lr0; linear lr0*p; "
                                    "study max(lr0*(0.5+0.5p), lr_floor)",
                                    std::nullopt, std::nullopt, {"constant", "linear", "study"}),
      Key<&C::ppo, &P::lr_floor>("ppo.lr_floor", "lower bound of the study schedule (unused by the others)", Ge(0)),
      Key<&C::ppo, &P::lr_rollbacks>("ppo.lr_rollbacks",
                                     "how often --on-nonfinite=rollback halved ppo.lr and ppo.lr_floor in this run "
                                     "(written by the run; its identity keeps the rates from before)",
                                     Ge(0), Le(64)),
      Key<&C::ppo, &P::gamma>("ppo.gamma", "discount factor (also VecNormalize's return discount)", Ge(0), Le(1)),
      Key<&C::ppo, &P::gae_lambda>("ppo.gae_lambda", "GAE lambda", Ge(0), Le(1)),
      Key<&C::ppo, &P::clip_range>("ppo.clip_range", "PPO ratio clip epsilon", Gt(0)),
      Key<&C::ppo, &P::clip_range_vf>("ppo.clip_range_vf", "value clip around the old value; 0 = off (SB3's None)",
                                      Ge(0)),
      Key<&C::ppo, &P::normalize_advantage>("ppo.normalize_advantage",
                                            "normalize advantages per minibatch (mean, unbiased std + 1e-8)"),
      Key<&C::ppo, &P::ent_coef>("ppo.ent_coef", "entropy bonus coefficient", Ge(0)),
      Key<&C::ppo, &P::vf_coef>("ppo.vf_coef", "value loss coefficient", Ge(0)),
      Key<&C::ppo, &P::max_grad_norm>("ppo.max_grad_norm", "global gradient norm clip; 0 = off", Ge(0)),
      Key<&C::ppo, &P::target_kl>("ppo.target_kl", "stop the epochs once approx_kl > 1.5 * target_kl; 0 = off",
                                  Ge(0)),
      Key<&C::ppo, &P::adam_eps>("ppo.adam_eps", "Adam epsilon (SB3 sets 1e-5, torch's default is 1e-8)", Gt(0)),
      Key<&C::ppo, &P::shards>("ppo.shards",
                               "fixed column blocks of each minibatch, computed in parallel and summed in order "
                               "(results depend on it, not on the thread count; at most one per column)",
                               Ge(1), Le(kMaxShards)),
      // norm: SB3 VecNormalize.
      Key<&C::norm, &N::norm_obs>("norm.norm_obs", "normalize observations by their running mean/std"),
      Key<&C::norm, &N::norm_reward>("norm.norm_reward", "scale rewards by the running std of the discounted return"),
      Key<&C::norm, &N::clip_obs>("norm.clip_obs", "clip normalized observations to +-clip_obs", Gt(0)),
      Key<&C::norm, &N::clip_reward>("norm.clip_reward", "clip normalized rewards to +-clip_reward", Gt(0)),
      Key<&C::norm, &N::epsilon>("norm.epsilon", "added to the variance before the square root", Gt(0)),
      // policy: the actor-critic MLP.
      Key<&C::policy, &Po::pi>("policy.pi", "hidden layer widths of the actor (of the shared trunk if shared_trunk)",
                               Ge(1), Le(4096)),
      Key<&C::policy, &Po::vf>("policy.vf", "hidden layer widths of the critic (must be [] if shared_trunk)", Ge(1),
                               Le(4096)),
      Key<&C::policy, &Po::activation>("policy.activation", "hidden activation", std::nullopt, std::nullopt,
                                       {"tanh", "relu"}),
      Key<&C::policy, &Po::init>("policy.init",
                                 "weights: torch's default Linear init, or SB3's orthogonal (sqrt 2, 0.01, 1; bias 0)",
                                 std::nullopt, std::nullopt, {"default", "orthogonal"}),
      Key<&C::policy, &Po::shared_trunk>("policy.shared_trunk",
                                         "actor and critic heads share the policy.pi hidden layers"),
      // nn: the arithmetic of the network's products.
      Key<&C::nn, &Nn::precision>("nn.precision",
                                  "float32; or bf16: forward and backward products with bf16 inputs and float32 sums "
                                  "(needs a CPU with AVX512_BF16); parameters and Adam stay float32",
                                  std::nullopt, std::nullopt, {"float32", "bf16"}),
      // oppo: the OPPO+ additions.
      Key<&C::oppo, &O::multi_batch>("oppo.multi_batch", "K rollouts with a fixed policy per update (1 = plain PPO)",
                                     Ge(1), Le(1024)),
      Key<&C::oppo, &O::reward_scale>("oppo.reward_scale",
                                      "clip rewards to +-reward_clip, then divide by the running reward std + 1e-8"),
      Key<&C::oppo, &O::reward_clip>("oppo.reward_clip", "clip bound of the OPPO+ reward scaling", Gt(0)),
      Key<&C::oppo, &O::bonus>("oppo.bonus",
                               "exploration bonus: none; study = beta*std(multi-batch rewards); "
                               "elliptical = beta*sqrt(phi^T Lambda^-1 phi)",
                               std::nullopt, std::nullopt, {"none", "study", "elliptical"}),
      Key<&C::oppo, &O::beta0>("oppo.beta0", "initial bonus weight, annealed as beta0 * (1 - u / U)", Ge(0)),
      Key<&C::oppo, &O::bonus_lambda>("oppo.bonus_lambda", "ridge lambda of the elliptical bonus: Lambda = lambda*I + "
                                                           "sum phi phi^T",
                                      Gt(0)),
      Key<&C::oppo, &O::bonus_scope>("oppo.bonus_scope", "what Lambda accumulates over before it is reset",
                                     std::nullopt, std::nullopt, {"multi_batch", "episode"}),
      Key<&C::oppo, &O::bonus_features>("oppo.bonus_features",
                                        "state: phi(s); state_action: phi(s) x e_a, one Lambda block per action",
                                        std::nullopt, std::nullopt, {"state", "state_action"}),
      Key<&C::oppo, &O::q_reward>("oppo.q_reward", "add the paper's q_reward q = r + gamma * q_prev to the reward"),
      Key<&C::oppo, &O::q_reward_scope>("oppo.q_reward_scope",
                                        "episode resets q at each episode start; multi_batch carries it across "
                                        "episodes within an update",
                                        std::nullopt, std::nullopt, {"episode", "multi_batch"}),
      Key<&C::oppo, &O::truncate>("oppo.truncate",
                                  "truncate the optimistic return targets to [0, V_max] (V_max = norm.clip_reward "
                                  "with reward normalization, else 1, the largest Minigrid reward)"),
      // run: budget, seeding, threads, bookkeeping.
      Key<&C::run, &R::total_timesteps>("run.total_timesteps",
                                        "env steps to train; rounded up to whole updates as SB3 does", Ge(1)),
      Key<&C::run, &R::seed>("run.seed", "master seed of layouts, actions, weights and minibatch order", Ge(0)),
      Key<&C::run, &R::threads>("run.threads", "worker threads; 0 = all cores", Ge(0), Le(kMaxThreads)),
      Key<&C::run, &R::mode>("run.mode", "sync: actors wait for each update; async: actors run ahead",
                             std::nullopt, std::nullopt, {"sync", "async"}),
      Key<&C::run, &R::max_policy_lag>("run.max_policy_lag", "async only: update u trains on data from policy version max(0, u - L), exactly",
                                       Ge(0)),
      Key<&C::run, &R::loop>("run.loop",
                             "learn: one SB3 learn() over the budget; study: the published scripts' outer loop "
                             "(reset, run.study_rounds unrecorded episodes, learn(n_steps * run.study_rounds))",
                             std::nullopt, std::nullopt, {"learn", "study"}),
      Key<&C::run, &R::study_rounds>("run.study_rounds",
                                     "run.loop = study: collection episodes per iteration and PPO updates per "
                                     "learn() call (the scripts' multi_batch_amnt)",
                                     Ge(1), Le(1024)),
      Key<&C::run, &R::checkpoint_every>("run.checkpoint_every", "write a checkpoint every N updates; 0 = final only",
                                         Ge(0)),
      Key<&C::run, &R::eval_episodes>("run.eval_episodes", "episodes per evaluation", Ge(1)),
      Key<&C::run, &R::eval_seed_offset>("run.eval_seed_offset",
                                         "evaluation layouts use seed + eval_seed_offset, disjoint from training",
                                         Ge(1)),
      Key<&C::run, &R::name>("run.name", "run label (run directory prefix); letters, digits, '.', '_', '-'"),
  };
}


}  // namespace

size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::span<const KeySpec> ConfigKeys() {
  static const std::vector<KeySpec> registry = BuildRegistry();
  return registry;
}

const KeySpec* FindKey(std::string_view key) {
  for (const KeySpec& spec : ConfigKeys()) {
    if (spec.key == key) return &spec;
  }
  return nullptr;
}

std::string_view SuggestKey(std::string_view unknown) {
  // A right name in the wrong section (`ppo.n_envs`) is the likeliest slip; then the nearest spelling.
  const std::string_view leaf = unknown.substr(unknown.find('.') == std::string_view::npos ? 0 : unknown.find('.') + 1);
  for (const KeySpec& spec : ConfigKeys()) {
    if (spec.Name() == leaf) return spec.key;
  }
  std::string_view best;
  size_t best_distance = std::numeric_limits<size_t>::max();
  for (const KeySpec& spec : ConfigKeys()) {
    const size_t d = EditDistance(unknown, spec.key);
    if (d < best_distance) {
      best_distance = d;
      best = spec.key;
    }
  }
  const size_t limit = std::max<size_t>(2, unknown.size() / 3);
  return best_distance <= limit ? best : std::string_view{};
}

std::string_view TypeName(KeyType type) {
  switch (type) {
    case KeyType::kBool: return "bool";
    case KeyType::kInt: return "int";
    case KeyType::kFloat: return "float";
    case KeyType::kEnum: return "enum";
    case KeyType::kIntList: return "int list";
    case KeyType::kString: return "string";
  }
  return "?";
}

std::string FormatDouble(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  std::string text(buf, res.ptr);
  // to_chars writes "3e-04"; "3e-4" reads the same and is how people write it.
  const auto e = text.find('e');
  if (e != std::string::npos) {
    size_t digits = e + 1;
    if (digits < text.size() && (text[digits] == '-' || text[digits] == '+')) ++digits;
    while (digits + 1 < text.size() && text[digits] == '0') text.erase(digits, 1);
    if (text[e + 1] == '+') text.erase(e + 1, 1);
  }
  return text;
}

std::string RangeText(const KeySpec& spec) {
  if (spec.type == KeyType::kEnum) {
    std::string out;
    for (size_t i = 0; i < spec.choices.size(); ++i) {
      if (i) out += ", ";
      out += spec.choices[i];
    }
    return out;
  }
  if (spec.lo && spec.hi) {
    return std::string("in ") + (spec.lo->inclusive ? "[" : "(") + FormatDouble(spec.lo->value) + ", " +
           FormatDouble(spec.hi->value) + (spec.hi->inclusive ? "]" : ")");
  }
  if (spec.lo) return std::string(spec.lo->inclusive ? ">= " : "> ") + FormatDouble(spec.lo->value);
  if (spec.hi) return std::string(spec.hi->inclusive ? "<= " : "< ") + FormatDouble(spec.hi->value);
  return "";
}

std::string FormatKeyValue(const KeySpec& spec, const KeyValue& value) {
  switch (spec.type) {
    case KeyType::kBool: return std::get<bool>(value) ? "true" : "false";
    case KeyType::kInt: return std::to_string(std::get<std::int64_t>(value));
    case KeyType::kFloat: {
      std::string text = FormatDouble(std::get<double>(value));
      // Keep floats floats when the text is read back as TOML.
      if (text.find_first_of(".eEni") == std::string::npos) text += ".0";
      return text;
    }
    case KeyType::kEnum: {
      std::string out = "\"";  // appended, not "\"" + s + "\"": GCC 12 misreports that as -Wrestrict (bug 105329)
      out += spec.choices.at(static_cast<std::size_t>(std::get<std::int64_t>(value)));
      return out += '"';
    }
    case KeyType::kString: {
      std::string out = "\"";
      for (char ch : std::get<std::string>(value)) {
        if (ch == '"' || ch == '\\') out += '\\';
        out += ch;
      }
      return out + "\"";
    }
    case KeyType::kIntList: {
      std::string out = "[";
      const auto& list = std::get<std::vector<std::int64_t>>(value);
      for (size_t i = 0; i < list.size(); ++i) {
        if (i) out += ", ";
        out += std::to_string(list[i]);
      }
      return out + "]";
    }
  }
  return "";
}

}  // namespace gridppo::ppo
