// Training, evaluation and checkpoints from Python, on the same code paths as the CLI:
//
//   train:           request -> tools::ResolveTrainTarget -> tools::RunTrainingSession (GIL released; after every
//                    update the GIL is taken back for Ctrl-C and the callback) -> result dict
//   evaluate:        run or checkpoint -> ppo::LoadPolicy -> ppo::EvaluateBoth -> `eval --json`'s JSON text
//   load_checkpoint: safetensors -> {name: numpy array}, metadata
//   _Policy:         ppo::LoadPolicy -> ppo::Policy (packed weights, frozen obs statistics) -> PolicyStep
//
// Threading: called with the GIL held; train and evaluate release it while the C++ work runs.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "nn/safetensors.h"
#include "ppo/checkpoint.h"
#include "ppo/policy.h"
#include "ppo/policy_step.h"
#include "ppo/trainer.h"
#include "tools/checkpoint_target.h"
#include "tools/config_options.h"
#include "tools/python/bindings.h"
#include "tools/train_session.h"

namespace py = pybind11;

namespace gridppo::python {
namespace {

// A run directory or checkpoint file that must exist: FileNotFoundError otherwise, as Python users expect.
tools::CheckpointTarget Checkpoint(const std::string& target) {
  RequirePath(target, "run directory or checkpoint");
  if (std::filesystem::is_directory(target)) {
    RequirePath((std::filesystem::path(target) / "checkpoints" / "latest.safetensors").string(), "checkpoint");
  }
  return tools::ResolveCheckpoint(target);
}

py::dict Train(const std::string& preset, std::optional<int64_t> seed, const std::string& out,
               const std::vector<std::string>& overrides, const std::string& config_file, const std::string& resume,
               bool quiet, int verbose, const std::optional<py::function>& callback) {
  if (!resume.empty()) RequirePath(resume, "run directory to resume");
  if (!config_file.empty()) RequirePath(config_file, "config file");
  tools::ConfigOptions request;
  request.preset = preset;
  request.config_file = config_file;
  request.sets = overrides;
  request.seed = seed;
  const tools::TrainTarget target = tools::ResolveTrainTarget(request, out, resume);
  const tools::RunDirLock lock = tools::ClaimRunDir(target);
  tools::ThreadLimit threads(target.config.run.threads);

  bool stop = false;
  std::optional<py::error_already_set> pending;  // KeyboardInterrupt, or what the callback raised
  ppo::SessionOptions so;
  so.out_dir = target.dir;
  so.resume = target.resume;
  so.verbose = verbose;
  // After every update (its checkpoint already written): Python's signal handlers run here, so Ctrl-C ends the run
  // after this update, cleanly; then the callback, which may ask to stop by returning False.
  so.on_update = [&](const ppo::Learner& learner) {
    py::gil_scoped_acquire gil;
    if (stop) return;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (callback) {
        py::dict metrics;
        for (const auto& [key, value] : learner.diagnostics()) metrics[py::str(key)] = value;
        const py::object verdict = (*callback)(learner.update(), metrics);
        if (verdict.is(py::bool_(false))) stop = true;
      }
    } catch (py::error_already_set& e) {
      pending.emplace(std::move(e));
      stop = true;
    }
  };
  so.stop_requested = [&stop] { return stop; };
  ppo::SessionResult r;
  {
    py::gil_scoped_release release;
    r = tools::RunTrainingSession(target.config, so, target.config.run.name, quiet, lock);
  }
  if (pending) {
    pending->restore();
    throw py::error_already_set();
  }
  py::dict result;
  result["out_dir"] = r.out_dir;
  result["stopped"] = r.stopped;
  result["timesteps"] = r.timesteps;
  result["train_seconds"] = r.train_seconds;
  result["eval_json"] = r.clean.episodes > 0 ? ppo::EvalJson(r.clean, r.study,
                                                              ppo::EvalProvenance{"train", ppo::IdentityOf(target.config),
                                                                                  r.timesteps})
                                             : std::string();
  return result;
}

std::string Evaluate(const std::string& target, int episodes, std::optional<int64_t> seed, bool deterministic) {
  if (episodes < 1) throw std::invalid_argument(fmt::format("episodes must be >= 1 (got {})", episodes));
  const std::string checkpoint = Checkpoint(target).checkpoint;
  ppo::LoadedPolicy policy = ppo::LoadPolicy(checkpoint);
  const ppo::CheckpointProgress from = ppo::ReadCheckpointProgress(checkpoint);
  if (seed) policy.config.run.seed = *seed;
  py::gil_scoped_release release;
  tools::ThreadLimit threads(policy.config.run.threads);
  ppo::EvalResult clean, study;
  ppo::EvaluateBoth(policy.net, policy.vecnorm, policy.config, episodes, deterministic, clean, study);
  return ppo::EvalJson(clean, study, ppo::EvalProvenance{"eval", from.identity, from.timesteps});
}

template <typename T>
py::array TensorArray(const nn::SafetensorsFile& f, const std::string& name, const std::vector<int64_t>& shape) {
  std::vector<py::ssize_t> dims(shape.begin(), shape.end());
  py::array_t<T> a(dims);
  f.CopyTo<T>(name, shape, a.mutable_data());
  return a;
}

py::tuple LoadCheckpoint(const std::string& target) {
  const nn::SafetensorsFile f = nn::SafetensorsFile::Read(Checkpoint(target).checkpoint);
  py::dict tensors;
  for (const auto& [name, e] : f.entries()) {
    py::array a;
    switch (e.dtype) {
      case nn::DType::kF32: a = TensorArray<float>(f, name, e.shape); break;
      case nn::DType::kF64: a = TensorArray<double>(f, name, e.shape); break;
      case nn::DType::kI32: a = TensorArray<int32_t>(f, name, e.shape); break;
      case nn::DType::kI64: a = TensorArray<int64_t>(f, name, e.shape); break;
      case nn::DType::kU8: a = TensorArray<uint8_t>(f, name, e.shape); break;
      case nn::DType::kU64: a = TensorArray<uint64_t>(f, name, e.shape); break;
    }
    tensors[py::str(name)] = a;
  }
  py::dict metadata;
  for (const auto& [k, v] : f.metadata()) metadata[py::str(k)] = v;
  return py::make_tuple(tensors, metadata);
}

// A checkpoint's policy for inference: obs (uint8 cells or float32, [B, view, view, 3] or [B, obs]) -> the frozen
// normalization -> actions (argmax, or draws keyed by (seed, call, row)) and values.
class NativePolicy {
 public:
  explicit NativePolicy(const std::string& target)
      : loaded_(ppo::LoadPolicy(Checkpoint(target).checkpoint)), policy_(loaded_.net, loaded_.config.norm) {
    policy_.Set(loaded_.net.params(), loaded_.vecnorm);
  }

  py::array_t<int64_t> Predict(const py::array& obs, bool deterministic) {
    const int b = Prepare(obs);
    const ppo::ActionDraw draw{.greedy = deterministic,
                               .seed = static_cast<uint64_t>(loaded_.config.run.seed),
                               .step = calls_++};
    {
      py::gil_scoped_release release;
      step_.Act(loaded_.net, policy_.weights(), x_.leftCols(b), draw, [](int k) { return k; });
    }
    py::array_t<int64_t> out(b);
    for (int k = 0; k < b; ++k) out.mutable_at(k) = step_.actions()[k];
    return out;
  }

  py::array_t<float> Value(const py::array& obs) {
    const int b = Prepare(obs);
    {
      py::gil_scoped_release release;
      step_.Values(loaded_.net, policy_.weights(), x_.leftCols(b));
    }
    py::array_t<float> out(b);
    for (int k = 0; k < b; ++k) out.mutable_at(k) = step_.value(k);
    return out;
  }

  const ppo::Config& config() const { return loaded_.config; }

 private:
  // Normalizes the batch into x_ (one column per sample) and returns its size.
  int Prepare(const py::array& obs) {
    const int d = loaded_.config.env.ObsSize();
    if (obs.ndim() < 1 || obs.size() == 0 || obs.size() % d != 0 || obs.shape(obs.ndim() - 1) == 0) {
      throw py::value_error(fmt::format("obs must be a batch of {}-value observations (got {} values)", d, obs.size()));
    }
    const int b = static_cast<int>(obs.size() / d);
    if (b > x_.cols()) {
      x_.resize(d, b);
      step_.Reserve(loaded_.net, b, ppo::ActOutputs::kActionsOnly);
    }
    const ppo::ObsNormalization norm = policy_.obs_normalization();
    if (obs.dtype().is(py::dtype::of<uint8_t>())) {
      const auto cells = py::array_t<uint8_t, py::array::c_style>::ensure(obs);
      norm.Apply(cells.data(), x_.data(), b);
    } else {
      const auto values = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(obs);
      if (!values) throw py::value_error("obs must be numeric");
      norm.Apply(values.data(), x_.data(), b);
    }
    return b;
  }

  ppo::LoadedPolicy loaded_;
  ppo::Policy policy_;
  ppo::PolicyStep step_;
  nn::Matrix x_;
  uint64_t calls_ = 0;
};

}  // namespace

void RegisterTraining(py::module_& m) {
  m.def("_train", &Train, py::arg("preset"), py::arg("seed"), py::arg("out"), py::arg("overrides"),
        py::arg("config_file"), py::arg("resume"), py::arg("quiet"), py::arg("verbose"), py::arg("callback"));
  m.def("_evaluate", &Evaluate, py::arg("target"), py::arg("episodes"), py::arg("seed"), py::arg("deterministic"));
  m.def("load_checkpoint", &LoadCheckpoint, py::arg("path"),
        "The checkpoint's tensors as numpy arrays (by name) and its metadata (config TOML, policy JSON, format).");
  py::class_<NativePolicy>(m, "_Policy")
      .def(py::init<const std::string&>(), py::arg("run_or_checkpoint"))
      .def("predict", &NativePolicy::Predict, py::arg("obs"), py::arg("deterministic") = true)
      .def("value", &NativePolicy::Value, py::arg("obs"))
      .def_property_readonly("config_toml", [](const NativePolicy& p) { return ppo::ToToml(p.config()); })
      .def_property_readonly("eval_seed", [](const NativePolicy& p) { return ppo::EvalSeed(p.config()); });
}

}  // namespace gridppo::python
