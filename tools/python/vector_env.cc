// _VectorEnv: Python actions -> checked into a uint8 buffer -> engine::BatchedEnv::Step (GIL released, in the env's
// own TBB arena) -> the engine's obs, rewards (float64, Minigrid's), flags and terminal obs exposed as read-only
// numpy views. The Python wrapper (gridppo/vector_env.py) copies them or hands the views out.
//
// Bad actions are rejected before anything moves, so a failed step leaves every env exactly where it was.
//
// Threading: one Python thread at a time per env (the GIL serializes callers); Step fans out to TBB workers.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tbb/task_arena.h>

#include <fmt/format.h>

#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/batched_env.h"
#include "engine/layout.h"
#include "engine/mission.h"
#include "engine/render.h"
#include "engine/trace.h"
#include "ppo/config.h"
#include "tools/python/bindings.h"

namespace py = pybind11;

namespace gridppo::python {
namespace {

// The env section of a config built from "env.KEY=VALUE" overrides, through the same registry as the CLI's --set.
engine::EnvConfig EnvConfigFrom(const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    if (o.rfind("env.n_envs=", 0) == 0) {
      throw std::invalid_argument("n_envs is not an env option here: pass num_envs");
    }
  }
  return ppo::LoadConfig("", std::nullopt, overrides).env;
}

class NativeVectorEnv {
 public:
  NativeVectorEnv(int num_envs, uint64_t seed, int threads, const std::vector<std::string>& overrides)
      : config_(EnvConfigFrom(overrides)), threads_(threads) {
    if (threads < 0 || threads > ppo::kMaxThreads) {
      throw std::invalid_argument(fmt::format("threads must be in [0, {}] (got {})", ppo::kMaxThreads, threads));
    }
    if (threads > 0) arena_ = std::make_unique<tbb::task_arena>(threads);
    Build(num_envs, seed);
  }

  // gymnasium's reset(seed=...): a new seed restarts every env's layout stream from episode 0. Without a seed,
  // the first reset after a build gives episode 0 (the construction seed's), and every later one starts each env's
  // next episode of its stream, as a seedless Minigrid reset draws a new layout.
  void Reset(std::optional<uint64_t> seed) {
    if (seed) {
      Build(env_->num_envs(), *seed);
    } else if (!started_) {
      Run([&] { env_->Reset(); });
    } else {
      std::vector<int> all(static_cast<size_t>(env_->num_envs()));
      for (int e = 0; e < env_->num_envs(); ++e) all[static_cast<size_t>(e)] = e;
      Run([&] { env_->ResetEnvs(all); });
    }
    started_ = true;
  }
  // The listed envs start their next episode (SB3's env_method("reset", indices=...)); the others go on.
  void ResetEnvs(const std::vector<int>& indices) {
    for (int i : indices) CheckIndex(i);
    Run([&] { env_->ResetEnvs(indices); });
  }

  // Returns the indices of the envs whose episode ended in this step (int64, ascending; empty for most steps of a
  // small batch), found in the same pass that fills the done column, so the wrapper touches only those envs.
  py::array_t<int64_t> Step(const py::handle& actions_in) {
    const int n = env_->num_envs();
    py::array arr = py::array::ensure(actions_in);
    if (!arr) throw py::value_error("actions must be an array of integers");
    if (arr.ndim() != 1 || arr.shape(0) != n) {
      std::string shape;
      for (py::ssize_t d = 0; d < arr.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(arr.shape(d));
      throw py::value_error(
          fmt::format("actions must have shape ({},) (got ({}{}))", n, shape, arr.ndim() == 1 ? "," : ""));
    }
    // Checked in the caller's own integer type: no converted copy of the batch on the way in.
    const py::dtype dt = arr.dtype();
    if (dt.kind() != 'i' && dt.kind() != 'u') {
      throw py::value_error(fmt::format("actions must be integers (got dtype {})", dt.attr("name").cast<std::string>()));
    }
    const bool is_signed = dt.kind() == 'i';
    switch (dt.itemsize()) {
      case 1: is_signed ? Check<int8_t>(arr) : Check<uint8_t>(arr); break;
      case 2: is_signed ? Check<int16_t>(arr) : Check<uint16_t>(arr); break;
      case 4: is_signed ? Check<int32_t>(arr) : Check<uint32_t>(arr); break;
      default: is_signed ? Check<int64_t>(arr) : Check<uint64_t>(arr); break;
    }
    size_t count = 0;
    {
      py::gil_scoped_release release;
      Run([&] { env_->Step(actions_); });
      const auto terminated = env_->terminated(), truncated = env_->truncated();
      for (int e = 0; e < n; ++e) {
        const uint8_t d = terminated[e] | truncated[e];
        done_[static_cast<size_t>(e)] = d;
        done_index_[count] = e;
        count += d;
      }
    }
    py::array_t<int64_t> out(static_cast<py::ssize_t>(count));
    std::copy_n(done_index_.begin(), count, out.mutable_data());
    return out;
  }

  // Read-only views into the engine's buffers, valid until the next reset with a seed (which rebuilds them). The
  // image views step over the mission ints that follow each image when env.mission_obs is set; the flat views are
  // the whole obs rows.
  py::array Obs(py::handle self) { return Image(env_->obs().data(), self); }
  py::array TerminalObs(py::handle self) { return Image(env_->terminal_obs().data(), self); }
  py::array ObsFlat(py::handle self) {
    return View(py::dtype::of<uint8_t>(), {env_->num_envs(), env_->obs_size()}, env_->obs().data(), self);
  }
  py::array TerminalObsFlat(py::handle self) {
    return View(py::dtype::of<uint8_t>(), {env_->num_envs(), env_->obs_size()}, env_->terminal_obs().data(), self);
  }
  // Minigrid's obs["direction"]: the agent_dir column.
  py::array Direction(py::handle self) {
    return View(py::dtype::of<uint8_t>(), {env_->num_envs()}, env_->batch().agent_dir.data(), self);
  }
  // The mission ints [N, 4] (TaskState.mission, in place in the task_state column); zeros for a family without.
  py::array MissionInts(py::handle self) {
    const engine::GridBatch& b = env_->batch();
    if (!b.keeps_task_state) {
      py::array_t<uint8_t> zeros({static_cast<py::ssize_t>(env_->num_envs()), py::ssize_t{engine::kMissionInts}});
      std::fill(zeros.mutable_data(), zeros.mutable_data() + zeros.size(), uint8_t{0});
      return zeros;
    }
    py::array a(py::dtype::of<uint8_t>(), {static_cast<py::ssize_t>(env_->num_envs()), py::ssize_t{engine::kMissionInts}},
                {static_cast<py::ssize_t>(sizeof(engine::TaskState)), py::ssize_t{1}}, b.task_state.data()->mission.data(),
                self);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  }
  // Minigrid's env.mission of each listed env.
  std::vector<std::string> Missions(const std::vector<int>& indices) const {
    std::vector<std::string> out;
    out.reserve(indices.size());
    for (int i : indices) {
      CheckIndex(i);
      out.push_back(engine::MissionText(env_->config().task, env_->task_state(i)));
    }
    return out;
  }
  // set_state: env `index` restarts on a Minigrid state (FORMAT_SUITE's header fields, as JSON text), continuing
  // at step_count. Everything is checked before the env changes, so bad input leaves it as it was.
  void SetState(int index, const std::string& state, int step_count) {
    CheckIndex(index);
    const engine::EnvConfig& c = env_->config();
    if (!c.IsCellTask()) throw py::value_error("set_state loads a Minigrid task's state; RobotToExit replays set_layout");
    engine::TaskLayout layout;
    try {
      layout = engine::ParseTaskState(state, c.task);
    } catch (const engine::TraceError& e) {
      throw py::value_error(e.what());
    }
    if (step_count < 0 || step_count >= c.MaxSteps()) {
      throw py::value_error(fmt::format("step_count must be in [0, {}) (got {})", c.MaxSteps(), step_count));
    }
    env_->SetTaskLayout(index, layout, step_count);
  }
  std::string GetState(int index) const {
    CheckIndex(index);
    if (!env_->config().IsCellTask()) throw py::value_error("get_state reads a Minigrid task's state");
    return engine::FormatTaskState(env_->config().task, env_->task_layout(index));
  }
  py::array Reward(py::handle self) {
    return View(py::dtype::of<double>(), {env_->num_envs()}, env_->reward().data(), self);
  }
  // The engine's 0/1 bytes, read as numpy bool (same size, same values).
  py::array Terminated(py::handle self) {
    return View(py::dtype::of<bool>(), {env_->num_envs()}, env_->terminated().data(), self);
  }
  // terminated | truncated of the last step.
  py::array Done(py::handle self) { return View(py::dtype::of<bool>(), {env_->num_envs()}, done_.data(), self); }
  py::array Truncated(py::handle self) {
    return View(py::dtype::of<bool>(), {env_->num_envs()}, env_->truncated().data(), self);
  }

  // An RGB uint8 [H, W, 3] frame of env `index`, drawn as `gridppo render` draws it.
  py::array Render(int index, int tile_px) {
    CheckIndex(index);
    const engine::EnvConfig& c = env_->config();
    const engine::Image img =
        c.IsCellTask() ? engine::RenderTaskFrame(env_->task_layout(index), c, tile_px)
                       : engine::RenderFrame(env_->layout(index), env_->agent_x(index), env_->agent_y(index),
                                             env_->agent_dir(index), c, tile_px);
    py::array_t<uint8_t> out({img.height, img.width, 3});
    std::copy(img.rgb.begin(), img.rgb.end(), out.mutable_data());
    return out;
  }

  // Replay: env `index` restarts its episode on the grid with these inner walls (border walls are implied).
  void SetLayout(int index, const std::vector<std::pair<int, int>>& walls) {
    CheckIndex(index);
    if (env_->config().IsCellTask()) throw py::value_error("set_layout replays RobotToExit walls only");
    engine::Layout layout = engine::EmptyLayout(config_.size);
    for (size_t k = 0; k < walls.size(); ++k) {
      const auto [x, y] = walls[k];
      if (const std::string why = engine::InnerWallError(config_.size, x, y); !why.empty()) {
        throw py::value_error(fmt::format("walls[{}] = {}", k, why));
      }
      layout.SetWall(x, y, true);
    }
    env_->SetLayout(index, layout);
  }

  py::tuple AgentState(int index) const {
    CheckIndex(index);
    return py::make_tuple(py::make_tuple(env_->agent_x(index), env_->agent_y(index)), env_->agent_dir(index));
  }

  int num_envs() const { return env_->num_envs(); }
  const engine::EnvConfig& config() const { return config_; }
  // The settings in force (a Minigrid task's own size and step limit).
  const engine::EnvConfig& env_config() const { return env_->config(); }
  int threads() const { return threads_; }

 private:
  void Build(int num_envs, uint64_t seed) {
    env_ = std::make_unique<engine::BatchedEnv>(config_, num_envs, seed);
    actions_.assign(num_envs, 0);
    done_.assign(num_envs, 0);
    done_index_.assign(num_envs, 0);
    started_ = false;
  }
  // Copies the caller's actions into actions_, or throws naming the first bad one (nothing is stepped then). The
  // common case is one branch-free pass the compiler vectorizes; only a failure looks for the culprit.
  template <typename T>
  void Check(const py::array& arr) {
    const auto c = py::array_t<T, py::array::c_style>::ensure(arr);  // no copy when already contiguous
    const T* v = c.data();
    const py::ssize_t n = c.shape(0);
    const auto bad = [](T a) {
      if constexpr (std::is_signed_v<T>) {
        return a < 0 || a >= static_cast<T>(engine::kNumActions);
      } else {
        return a >= static_cast<T>(engine::kNumActions);
      }
    };
    bool any_bad = false;
    for (py::ssize_t e = 0; e < n; ++e) {
      any_bad |= bad(v[e]);
      actions_[e] = static_cast<uint8_t>(v[e]);
    }
    if (!any_bad) return;
    for (py::ssize_t e = 0; e < n; ++e) {
      if (bad(v[e])) {
        // In the caller's own type: a uint64 2^64 - 1 is that, not -1.
        throw py::value_error(fmt::format("actions[{}] = {} is not an action (0..{})", e, +v[e], engine::kNumActions - 1));
      }
    }
  }
  template <typename F>
  void Run(F&& f) {
    if (arena_) {
      arena_->execute(f);
    } else {
      f();
    }
  }
  void CheckIndex(int index) const {
    if (index < 0 || index >= env_->num_envs()) {
      throw py::index_error(fmt::format("env index {} is outside 0..{}", index, env_->num_envs() - 1));
    }
  }
  py::array Image(const uint8_t* data, py::handle base) const {
    const py::ssize_t v = env_->config().view_size, row = env_->obs_size();
    py::array a(py::dtype::of<uint8_t>(), {static_cast<py::ssize_t>(env_->num_envs()), v, v, py::ssize_t{3}},
                {row, 3 * v, py::ssize_t{3}, py::ssize_t{1}}, data, base);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  }
  static py::array View(const py::dtype& dtype, std::vector<py::ssize_t> shape, const void* data, py::handle base) {
    py::array a(dtype, shape, {}, data, base);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  }

  engine::EnvConfig config_;
  int threads_;
  std::unique_ptr<tbb::task_arena> arena_;
  std::unique_ptr<engine::BatchedEnv> env_;
  std::vector<uint8_t> actions_;
  std::vector<uint8_t> done_;        // the last step's terminated | truncated, read as numpy bool
  std::vector<int64_t> done_index_;  // scratch of Step: the ended envs' indices
  bool started_ = false;  // whether a reset has run since the last build
};

}  // namespace

void RegisterVectorEnv(py::module_& m) {
  py::class_<NativeVectorEnv>(m, "_VectorEnv")
      .def(py::init<int, uint64_t, int, const std::vector<std::string>&>(), py::arg("num_envs"), py::arg("seed"),
           py::arg("threads"), py::arg("overrides"))
      .def("reset", &NativeVectorEnv::Reset, py::arg("seed") = py::none())
      .def("reset_envs", &NativeVectorEnv::ResetEnvs, py::arg("indices"))
      .def("step", &NativeVectorEnv::Step, py::arg("actions"))
      .def_property_readonly("obs", [](py::object self) { return self.cast<NativeVectorEnv&>().Obs(self); })
      .def_property_readonly("terminal_obs",
                             [](py::object self) { return self.cast<NativeVectorEnv&>().TerminalObs(self); })
      .def_property_readonly("reward", [](py::object self) { return self.cast<NativeVectorEnv&>().Reward(self); })
      .def_property_readonly("terminated",
                             [](py::object self) { return self.cast<NativeVectorEnv&>().Terminated(self); })
      .def_property_readonly("done", [](py::object self) { return self.cast<NativeVectorEnv&>().Done(self); })
      .def_property_readonly("truncated",
                             [](py::object self) { return self.cast<NativeVectorEnv&>().Truncated(self); })
      .def_property_readonly("obs_flat", [](py::object self) { return self.cast<NativeVectorEnv&>().ObsFlat(self); })
      .def_property_readonly("terminal_obs_flat",
                             [](py::object self) { return self.cast<NativeVectorEnv&>().TerminalObsFlat(self); })
      .def_property_readonly("direction",
                             [](py::object self) { return self.cast<NativeVectorEnv&>().Direction(self); })
      .def_property_readonly("mission_ints",
                             [](py::object self) { return self.cast<NativeVectorEnv&>().MissionInts(self); })
      .def("missions", &NativeVectorEnv::Missions, py::arg("indices"))
      .def("set_state", &NativeVectorEnv::SetState, py::arg("index"), py::arg("state"), py::arg("step_count") = 0)
      .def("get_state", &NativeVectorEnv::GetState, py::arg("index"))
      .def_property_readonly("task", [](const NativeVectorEnv& e) { return std::string(engine::TaskName(e.env_config().task)); })
      .def_property_readonly("width", [](const NativeVectorEnv& e) { return e.env_config().Width(); })
      .def_property_readonly("height", [](const NativeVectorEnv& e) { return e.env_config().Height(); })
      .def_property_readonly("mission_obs", [](const NativeVectorEnv& e) { return e.env_config().mission_obs; })
      .def("render", &NativeVectorEnv::Render, py::arg("index") = 0, py::arg("tile_px") = 32)
      .def("set_layout", &NativeVectorEnv::SetLayout, py::arg("index"), py::arg("walls"))
      .def("agent_state", &NativeVectorEnv::AgentState, py::arg("index"))
      .def_property_readonly("num_envs", &NativeVectorEnv::num_envs)
      .def_property_readonly("num_actions",
                             [](const NativeVectorEnv& e) { return engine::TaskActionCount(e.env_config().task); })
      .def_property_readonly("view_size", [](const NativeVectorEnv& e) { return e.env_config().view_size; })
      .def_property_readonly("max_steps", [](const NativeVectorEnv& e) { return e.env_config().MaxSteps(); })
      .def_property_readonly("size", [](const NativeVectorEnv& e) { return e.env_config().size; });
  // gridppo.tasks(): every task id with the settings its Minigrid constructor fixes.
  m.def("_tasks", [] {
    py::list out;
    for (int i = 0; i < engine::kNumTasks; ++i) {
      const auto task = static_cast<engine::Task>(i);
      const engine::TaskSpec& s = engine::Spec(task);
      py::list objects;
      for (int t = 0; t < 11; ++t)
        if (engine::TaskObjectTypes(task) >> t & 1) objects.append(std::string(engine::ObjectName(t)));
      py::dict d;
      d["id"] = std::string(s.name);
      d["family"] = std::string(engine::FamilyName(s.family));
      d["width"] = s.width;
      d["height"] = s.height;
      d["max_steps"] = s.max_steps;
      d["actions"] = engine::TaskActionCount(task);
      d["see_through_walls"] = s.see_through_walls;
      d["objects"] = objects;
      d["mission"] = std::string(engine::MissionKind(s.family));
      out.append(d);
    }
    return out;
  });
}

}  // namespace gridppo::python
