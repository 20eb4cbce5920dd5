// Config layers: TOML nodes / "key=value" text -> registry checks (type, range, enum) -> Config fields; then the
// cross-field rules of Validate(). Everything key-specific comes from ppo/config_keys.h.
#include "ppo/config.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <toml++/toml.h>

#include "nn/precision.h"
#include "nn/user_file.h"
#include "ppo/checked_int.h"
#include "ppo/config_keys.h"
#include "ppo/preset_registry.h"

namespace gridppo::ppo {
namespace {

// Renders a TOML value the way the user wrote it, for the "(got ...)" part of messages.
std::string Describe(const toml::node& node) {
  if (const auto* s = node.as_string()) return "\"" + s->get() + "\"";
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* f = node.as_floating_point()) return FormatDouble(f->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = node.as_array()) {
    std::string out = "[";
    for (size_t k = 0; k < a->size(); ++k) {
      if (k) out += ", ";
      out += Describe(*a->get(k));
    }
    return out + "]";
  }
  if (node.is_table()) return "a table";
  return "a date/time";
}

[[noreturn]] void Fail(const KeySpec& spec, std::string_view rule, const std::string& got) {
  throw ConfigError(std::string(spec.key) + " " + std::string(rule) + " (got " + got + ")");
}

bool Satisfies(double v, const KeySpec& spec) {
  if (spec.lo && !(spec.lo->inclusive ? v >= spec.lo->value : v > spec.lo->value)) return false;
  if (spec.hi && !(spec.hi->inclusive ? v <= spec.hi->value : v < spec.hi->value)) return false;
  return true;
}

std::int64_t CheckedInt(const KeySpec& spec, std::int64_t v, std::string_view what, const std::string& got) {
  if (!Satisfies(static_cast<double>(v), spec)) Fail(spec, std::string(what) + "must be " + RangeText(spec), got);
  if (v < spec.type_min) Fail(spec, std::string(what) + "must be >= " + std::to_string(spec.type_min), got);
  if (v > spec.type_max) Fail(spec, std::string(what) + "must be <= " + std::to_string(spec.type_max), got);
  return v;
}

// The rule of an enum whose choices are listed elsewhere: where, and the nearest choice by spelling.
std::string EnumListedRule(const KeySpec& spec, const toml::node& node) {
  std::string rule = "must be one of the " + std::to_string(spec.choices.size()) + " " + std::string(spec.choices_listed_by);
  if (const auto* s = node.as_string()) {
    std::string_view best;
    size_t best_distance = std::numeric_limits<size_t>::max();
    for (std::string_view c : spec.choices) {
      const size_t d = EditDistance(s->get(), c);
      if (d < best_distance) best_distance = d, best = c;
    }
    if (best_distance <= std::max<size_t>(2, s->get().size() / 4)) rule += " (did you mean '" + std::string(best) + "'?)";
  }
  return rule;
}

// One TOML node -> the key's value, or a ConfigError naming the key, the rule and the value: as the user wrote it
// when that is known (`1e3` is not an integer, though it is 1000; `1e-400` is not > 0, though it rounds to 0).
KeyValue Convert(const KeySpec& spec, const toml::node& node, const std::string& written = {}) {
  const std::string got = written.empty() ? Describe(node) : written;
  switch (spec.type) {
    case KeyType::kBool:
      if (const auto* b = node.as_boolean()) return b->get();
      Fail(spec, "must be a boolean (true or false)", got);
    case KeyType::kInt:
      if (const auto* i = node.as_integer()) return CheckedInt(spec, i->get(), "", got);
      Fail(spec, "must be an integer", got);
    case KeyType::kFloat: {
      double v;
      if (const auto* f = node.as_floating_point()) {
        v = f->get();
      } else if (const auto* i = node.as_integer()) {
        v = static_cast<double>(i->get());
      } else {
        Fail(spec, "must be a number", got);
      }
      if (!std::isfinite(v)) Fail(spec, "must be a finite number", got);
      const std::string range = RangeText(spec);
      if (!Satisfies(v, spec)) Fail(spec, "must be " + range, got);
      return v;
    }
    case KeyType::kEnum: {
      if (const auto* s = node.as_string()) {
        const auto it = std::find(spec.choices.begin(), spec.choices.end(), s->get());
        if (it != spec.choices.end()) return static_cast<std::int64_t>(it - spec.choices.begin());
      }
      if (spec.choices_listed_by.empty()) Fail(spec, "must be one of " + RangeText(spec), got);
      Fail(spec, EnumListedRule(spec, node), got);
    }
    case KeyType::kString: {
      const auto* s = node.as_string();
      if (!s) Fail(spec, "must be a string", got);
      const bool ok = std::all_of(s->get().begin(), s->get().end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '_' || ch == '-';
      });
      if (!ok) Fail(spec, "may only contain letters, digits, '.', '_' and '-'", got);
      return s->get();
    }
    case KeyType::kIntList: {
      const auto* a = node.as_array();
      if (!a) Fail(spec, "must be a list of integers", got);
      std::vector<std::int64_t> list;
      for (const toml::node& item : *a) {
        const auto* i = item.as_integer();
        if (!i) Fail(spec, "must be a list of integers", got);
        list.push_back(CheckedInt(spec, i->get(), "entries ", got));
      }
      return list;
    }
  }
  Fail(spec, "has an unknown type", got);
}

std::string UnknownKeyMessage(std::string_view key) {
  std::string message = "unknown key '" + std::string(key) + "'";
  const std::string_view hint = SuggestKey(key);
  if (!hint.empty()) message += " (did you mean '" + std::string(hint) + "'?)";
  return message;
}

std::string Location(std::string_view source, const toml::source_region& region) {
  return std::string(source) + ":" + std::to_string(region.begin.line) + ":" + std::to_string(region.begin.column) +
         ": ";
}

bool IsSectionPrefix(std::string_view path) {
  for (const KeySpec& spec : ConfigKeys()) {
    if (spec.key.size() > path.size() && spec.key.substr(0, path.size()) == path && spec.key[path.size()] == '.') {
      return true;
    }
  }
  return false;
}

// The value's text in the TOML source, when its region is one line of plain ASCII (toml++ counts columns in code
// points) and it reads back as the same value; "" otherwise, and the message describes the parsed value.
std::string WrittenValue(std::string_view text, const toml::node& node) {
  const toml::source_region& r = node.source();
  if (!node.is_number() || text.empty() || r.begin.line == 0 || r.begin.line != r.end.line ||
      r.end.column <= r.begin.column) {
    return {};
  }
  size_t at = 0;
  for (toml::source_index line = 1; line < r.begin.line; ++line) {
    at = text.find('\n', at);
    if (at == std::string_view::npos) return {};
    ++at;
  }
  const std::string_view rest = text.substr(at, text.find('\n', at) - at);
  if (r.end.column - 1 > rest.size()) return {};
  const std::string_view prefix = rest.substr(0, r.end.column - 1);
  const auto non_ascii = [](char c) { return static_cast<unsigned char>(c) >= 0x80; };
  if (std::any_of(prefix.begin(), prefix.end(), non_ascii)) return {};
  std::string written(prefix.substr(r.begin.column - 1));
  try {
    const toml::table t = toml::parse("v = " + written);
    if (const toml::node* v = t.get("v"); v == nullptr || Describe(*v) != Describe(node)) return {};
  } catch (const toml::parse_error&) {
    return {};
  }
  return written;
}

void ApplyTable(Config& cfg, const toml::table& table, const std::string& prefix, std::string_view source,
                std::string_view source_text) {
  for (const auto& [name, node] : table) {
    const std::string path = prefix.empty() ? std::string(name.str()) : prefix + "." + std::string(name.str());
    const KeySpec* spec = FindKey(path);
    if (spec != nullptr) {
      try {
        spec->set(cfg, Convert(*spec, node, WrittenValue(source_text, node)));
      } catch (const ConfigError& e) {
        throw ConfigError(Location(source, node.source()) + e.what());
      }
    } else if (const auto* sub = node.as_table(); sub && (IsSectionPrefix(path) || !sub->empty())) {
      // Unknown sections still report their keys, with a suggestion each.
      ApplyTable(cfg, *sub, path, source, source_text);
    } else {
      throw ConfigError(Location(source, name.source()) + UnknownKeyMessage(path));
    }
  }
}

std::string Trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return std::string(s.substr(b, e - b + 1));
}

[[noreturn]] void FailOverflow(const std::string& formula, const std::string& values) {
  throw ConfigError(formula + " overflows a 64-bit integer (got " + values + ")");
}

std::string ListText(const std::vector<int>& list) {
  std::string out = "[";
  for (size_t i = 0; i < list.size(); ++i) out += (i ? ", " : "") + std::to_string(list[i]);
  return out + "]";
}

}  // namespace

void ApplyToml(Config& cfg, std::string_view toml_text, std::string_view source) {
  toml::table table;
  try {
    table = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    throw ConfigFileError(Location(source, e.source()) + "TOML syntax error: " + std::string(e.description()));
  }
  ApplyTable(cfg, table, "", source, toml_text);
}

void ApplyTomlFile(Config& cfg, const std::string& path) {
  std::string text;
  try {
    text = nn::ReadUserFile(path, nn::kMaxConfigBytes, "config file");
  } catch (const nn::FileReadError& e) {
    throw ConfigFileError(e.what());
  }
  ApplyToml(cfg, text, path);
}

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const PresetSource& p : PresetSources()) names.emplace_back(p.name);
  return names;
}

void ApplyPreset(Config& cfg, std::string_view preset) {
  const PresetSource* source = FindPreset(preset);
  if (source == nullptr) {
    std::string valid;
    for (const std::string& name : PresetNames()) valid += (valid.empty() ? "" : ", ") + name;
    throw ConfigError("unknown preset '" + std::string(preset) + "' (valid: " + valid + ")");
  }
  ApplyToml(cfg, source->toml, "preset " + std::string(preset));
}

void ApplyOverride(Config& cfg, std::string_view key_equals_value) {
  const auto eq = key_equals_value.find('=');
  if (eq == std::string_view::npos) {
    throw ConfigError("--set expects key=value (got \"" + std::string(key_equals_value) + "\")");
  }
  const std::string key = Trim(key_equals_value.substr(0, eq));
  const std::string text = Trim(key_equals_value.substr(eq + 1));
  const KeySpec* spec = FindKey(key);
  if (spec == nullptr) throw ConfigError(UnknownKeyMessage(key));

  // Strings and enums are taken as typed (quotes optional); everything else is read as one TOML value, with a plain
  // strtod reading for numbers TOML rejects (".5"), and falls back to a string so that the type error shows it.
  const bool quoted = text.size() >= 2 && text.front() == '"' && text.back() == '"';
  toml::table holder;
  if ((spec->type == KeyType::kString || spec->type == KeyType::kEnum) && !quoted) {
    holder.insert("v", text);
  } else {
    bool parsed = false;
    if (text.find_first_of("\n\r") == std::string::npos && !text.empty()) {
      try {
        toml::table t = toml::parse("v = " + text);
        if (t.size() == 1 && t.contains("v")) {
          holder = std::move(t);
          parsed = true;
        }
      } catch (const toml::parse_error&) {
      }
    }
    // A whole number TOML cannot hold (beyond 64 bits) is reported as typed, not as the double strtod makes of it.
    const size_t sign = !text.empty() && (text[0] == '+' || text[0] == '-') ? 1 : 0;
    const bool whole = text.size() > sign && text.find_first_not_of("0123456789", sign) == std::string::npos;
    if (!parsed && spec->type == KeyType::kInt && whole) {
      const bool negative = text[0] == '-';
      if (negative ? spec->lo.has_value() : spec->hi.has_value()) Fail(*spec, "must be " + RangeText(*spec), text);
      Fail(*spec,
           negative ? "must be >= " + std::to_string(spec->type_min) : "must be <= " + std::to_string(spec->type_max),
           text);
    }
    if (!parsed) {
      char* end = nullptr;
      const double d = std::strtod(text.c_str(), &end);
      if (!text.empty() && end == text.c_str() + text.size()) {
        holder.insert("v", d);
      } else {
        holder.insert("v", text);
      }
    }
  }
  // A number is quoted as typed (the parsed value may differ: 1e3 is a float, 1e-400 is 0); the other types keep
  // Describe's form, quotes included.
  const toml::node& value = *holder.get("v");
  spec->set(cfg, Convert(*spec, value, value.is_number() ? text : std::string()));
}

void Validate(const Config& cfg) {
  for (const KeySpec& spec : ConfigKeys()) {
    const KeyValue v = spec.get(cfg);
    if (const auto* s = std::get_if<std::string>(&v); s && s->size() > kMaxStringValueBytes) {
      throw ConfigError(std::string(spec.key) + " must be at most " + std::to_string(kMaxStringValueBytes) +
                        " bytes long (got " + std::to_string(s->size()) + " bytes)");
    }
    if (const auto* l = std::get_if<std::vector<std::int64_t>>(&v); l && l->size() > kMaxListValueLength) {
      throw ConfigError(std::string(spec.key) + " must have at most " + std::to_string(kMaxListValueLength) +
                        " entries (got " + std::to_string(l->size()) + ")");
    }
  }
  try {
    static_cast<const engine::EnvConfig&>(cfg.env).Validate();
  } catch (const engine::EnvConfigError& e) {
    throw ConfigError(e.what());
  }
  // Every derived size, checked before any other rule computes with it (signed overflow is undefined behaviour).
  const std::optional<std::int64_t> rollout_checked = CheckedMul(cfg.ppo.n_steps, cfg.env.n_envs);
  if (!rollout_checked) {
    FailOverflow("ppo.n_steps * env.n_envs",
                 std::to_string(cfg.ppo.n_steps) + " and " + std::to_string(cfg.env.n_envs));
  }
  const std::optional<std::int64_t> update_checked = CheckedMul(*rollout_checked, cfg.oppo.multi_batch);
  if (!update_checked) {
    FailOverflow("ppo.n_steps * env.n_envs * oppo.multi_batch",
                  std::to_string(*rollout_checked) + " and " + std::to_string(cfg.oppo.multi_batch));
  }
  if (*update_checked > std::numeric_limits<int>::max()) {
    throw ConfigError("n_steps * n_envs * multi_batch must be <= " + std::to_string(std::numeric_limits<int>::max()) +
                      " (got " + std::to_string(*update_checked) + ")");
  }
  // The budget rounded up to whole updates (what NumUpdates and TrainedTimesteps compute) must be a step count.
  if (!CheckedMul(CeilDiv(cfg.run.total_timesteps, *update_checked), *update_checked)) {
    throw ConfigError("run.total_timesteps rounded up to whole updates of n_steps * n_envs * multi_batch overflows a "
                      "64-bit integer (got " + std::to_string(cfg.run.total_timesteps) + " and " +
                      std::to_string(*update_checked) + ")");
  }
  if (!CheckedMul(*update_checked, cfg.run.study_rounds)) {
    FailOverflow("ppo.n_steps * env.n_envs * oppo.multi_batch * run.study_rounds",
                  std::to_string(*update_checked) + " and " + std::to_string(cfg.run.study_rounds));
  }
  // The async ring holds (max_policy_lag + 1) * multi_batch slabs, an int.
  const std::optional<std::int64_t> ring = CheckedMul(std::int64_t{cfg.run.max_policy_lag} + 1, cfg.oppo.multi_batch);
  if (!ring || *ring > std::numeric_limits<int>::max()) {
    throw ConfigError("(run.max_policy_lag + 1) * oppo.multi_batch must be <= " +
                      std::to_string(std::numeric_limits<int>::max()) + " (got " +
                      std::to_string(cfg.run.max_policy_lag) + " and " + std::to_string(cfg.oppo.multi_batch) + ")");
  }
  const std::int64_t rollout = RolloutSize(cfg);
  if (rollout % cfg.ppo.batch_size != 0) {
    throw ConfigError("n_steps * n_envs must be divisible by batch_size (got " + std::to_string(rollout) + " and " +
                      std::to_string(cfg.ppo.batch_size) + ")");
  }
  if (!CheckedAdd(cfg.run.seed, cfg.run.eval_seed_offset)) {
    throw ConfigError("run.seed + run.eval_seed_offset must be <= " +
                      std::to_string(std::numeric_limits<std::int64_t>::max()) + " (got " +
                      std::to_string(cfg.run.seed) + " and " + std::to_string(cfg.run.eval_seed_offset) + ")");
  }
  // SB3 asserts the same: the unbiased std of one advantage is undefined.
  if (cfg.ppo.normalize_advantage && cfg.ppo.batch_size < 2) {
    throw ConfigError("ppo.batch_size must be > 1 when ppo.normalize_advantage is true (got " +
                      std::to_string(cfg.ppo.batch_size) + ")");
  }
  if (cfg.ppo.lr_schedule == LrSchedule::kStudy && cfg.ppo.lr_floor > cfg.ppo.lr) {
    throw ConfigError("ppo.lr_floor must be <= ppo.lr with the study schedule (got " + FormatDouble(cfg.ppo.lr_floor) +
                      " and " + FormatDouble(cfg.ppo.lr) + ")");
  }
  if (cfg.policy.shared_trunk && !cfg.policy.vf.empty()) {
    throw ConfigError("policy.vf must be empty when policy.shared_trunk is true (got " + ListText(cfg.policy.vf) + ")");
  }
  try {
    nn::CheckPrecisionSupported(cfg.nn.precision);  // refused here, before any run directory is made
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
  if (cfg.run.loop == RunLoop::kStudy) {
    // The scripts' `if done: break` reads one env's flag, and learn(n_steps * K) trains one rollout per update.
    if (cfg.env.n_envs != 1) {
      throw ConfigError("env.n_envs must be 1 when run.loop is \"study\" (got " + std::to_string(cfg.env.n_envs) + ")");
    }
    if (cfg.oppo.multi_batch != 1) {
      throw ConfigError("oppo.multi_batch must be 1 when run.loop is \"study\" (got " +
                        std::to_string(cfg.oppo.multi_batch) + "); run.study_rounds sets the rounds");
    }
    if (cfg.run.mode != RunMode::kSync) {
      throw ConfigError("run.mode must be \"sync\" when run.loop is \"study\" (got \"async\")");
    }
    if (cfg.run.total_timesteps < RolloutSize(cfg) * cfg.run.study_rounds) {
      throw ConfigError(
          "run.total_timesteps must be >= n_steps * n_envs * run.study_rounds when run.loop is \"study\" (got " +
                        std::to_string(cfg.run.total_timesteps) + " and " +
                        std::to_string(RolloutSize(cfg) * cfg.run.study_rounds) + ")");
    }
  }
  // The elliptical bonus's features are the critic's last hidden layer.
  const std::vector<int>& critic_hidden = cfg.policy.shared_trunk ? cfg.policy.pi : cfg.policy.vf;
  if (cfg.oppo.bonus == BonusKind::kElliptical && critic_hidden.empty()) {
    throw ConfigError(std::string(cfg.policy.shared_trunk ? "policy.pi" : "policy.vf") +
                      " must have a hidden layer when oppo.bonus is \"elliptical\" (got [])");
  }
}

Config LoadConfig(std::string_view preset, const std::optional<std::string>& toml_path,
                  const std::vector<std::string>& overrides) {
  Config cfg;
  if (!preset.empty()) ApplyPreset(cfg, preset);
  if (toml_path) ApplyTomlFile(cfg, *toml_path);
  for (const std::string& o : overrides) ApplyOverride(cfg, o);
  Validate(cfg);
  return cfg;
}

std::string ToToml(const Config& cfg) {
  std::string out = "# gridppo configuration: every key, with its doc and its allowed range or values.\n";
  std::string_view section;
  for (const KeySpec& spec : ConfigKeys()) {
    if (spec.Section() != section) {
      section = spec.Section();
      out += "\n[" + std::string(section) + "]\n";
    }
    const std::string range = RangeText(spec);
    out += "# " + std::string(spec.doc) + (range.empty() ? "" : " (" + range + ")") + "\n";
    out += std::string(spec.Name()) + " = " + FormatKeyValue(spec, spec.get(cfg)) + "\n";
  }
  return out;
}

std::string DescribeKeys() {
  const Config defaults;
  std::string out = "| key | type | default | range / values | doc |\n|---|---|---|---|---|\n";
  for (const KeySpec& spec : ConfigKeys()) {
    std::string range = RangeText(spec);
    if (spec.type == KeyType::kIntList && !range.empty()) range = "each " + range;
    out += "| `" + std::string(spec.key) + "` | " + std::string(TypeName(spec.type)) + " | `" +
           FormatKeyValue(spec, spec.get(defaults)) + "` | " + range + " | " + std::string(spec.doc) + " |\n";
  }
  return out;
}

bool SameValues(const Config& a, const Config& b) {
  return std::all_of(ConfigKeys().begin(), ConfigKeys().end(),
                     [&](const KeySpec& spec) { return spec.get(a) == spec.get(b); });
}

std::int64_t RolloutSize(const Config& cfg) {
  return static_cast<std::int64_t>(cfg.ppo.n_steps) * cfg.env.n_envs;
}

std::int64_t UpdateSize(const Config& cfg) { return RolloutSize(cfg) * cfg.oppo.multi_batch; }

std::int64_t NumUpdates(const Config& cfg) {
  const std::int64_t per_update = UpdateSize(cfg);
  if (cfg.run.loop == RunLoop::kStudy) {
    return cfg.run.total_timesteps / (per_update * cfg.run.study_rounds) * cfg.run.study_rounds;
  }
  return CeilDiv(cfg.run.total_timesteps, per_update);  // Validate() checked that the product fits
}

std::int64_t TrainedTimesteps(const Config& cfg) { return NumUpdates(cfg) * UpdateSize(cfg); }

std::int64_t EvalSeed(const Config& cfg) { return cfg.run.seed + cfg.run.eval_seed_offset; }

}  // namespace gridppo::ppo
