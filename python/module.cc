// `import budvln`: budvln's environments and dataset tools for Python users
// (pybind11). Built by CMake with every preset into build/<preset>/python/;
// `PYTHONPATH=build/release/python python3 -c "import budvln"`.
//
//   budvln.VecEnv(dataset, split, num_envs, threads, config=None, seed=0, ...)
//       reset() -> obs;  step(actions) -> (obs, reward, done, info)
//       send(actions); recv() -> (obs, reward, done, info)   (steps while Python runs)
//   budvln.generate(preset, out, seed=1, threads=0, config=None)
//   budvln.read_dataset(root, split) -> list of episode dicts; write_dataset(...)
//   budvln.read_predictions(path) / write_predictions(predictions, path)
//   budvln.evaluate_predictions(root, split, predictions, config=None)
//   budvln.render(root, scene_id, position, yaw, config=None) -> (rgb, depth)
//   budvln.Error: every failure, with the CLI's one-line message
//
// Observations are numpy arrays viewing the VecEnv's own buffers (no copy):
// they stay valid until the next reset/step/recv, which overwrites them;
// copy an array to keep it. Stepping releases the GIL.
//
// Thread safety: a VecEnv is used from one Python thread at a time (calls
// on it while a send() is pending raise budvln.Error).
#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "apps/build_info.h"
#include "apps/cli.h"
#include "core/config.h"
#include "core/error.h"
#include "env/confidence.h"
#include "env/dataset.h"
#include "env/env_config.h"
#include "env/render/render_config.h"
#include "env/scene_cache.h"
#include "gen/gen_config.h"
#include "gen/generate.h"
#include "model/onnx_encoder.h"
#include "python/tools.h"
#include "python/vec_env.h"

namespace py = pybind11;

namespace budvln::python {
namespace {

// A config of the full schema from None, a YAML file's path, or a dict of
// sections ({"env": {"max_steps": 300}} or {"env.max_steps": 300}).
config::Config ConfigFrom(const py::object& config) {
  std::string path;
  std::vector<std::string> overrides;
  if (py::isinstance<py::str>(config)) {
    path = config.cast<std::string>();
  } else if (py::isinstance<py::dict>(config)) {
    const py::module_ json = py::module_::import("json");
    std::function<void(const py::dict&, const std::string&)> flatten =
        [&](const py::dict& d, const std::string& prefix) {
          for (const auto& [k, v] : d) {
            const std::string key = prefix + py::str(k).cast<std::string>();
            if (py::isinstance<py::dict>(v)) {
              flatten(v.cast<py::dict>(), key + ".");
            } else {
              overrides.push_back(key + "=" + json.attr("dumps")(v).cast<std::string>());
            }
          }
        };
    flatten(config.cast<py::dict>(), "");
  } else if (!config.is_none()) {
    throw py::type_error("config: expected None, a YAML file's path or a dict");
  }
  return config::Config::Load(apps::FullSchema(), path, overrides);
}

// An episode's metrics under the names reports use (env/confidence.h: ne,
// os, sr, spl, ndtw, sdtw, tl), and its step count.
py::dict MetricsDict(const EpisodeMetrics& m) {
  py::dict d;
  for (const env::ReportedMetric& r : env::kReportedMetrics) d[r.name] = m.*r.member;
  d["steps"] = m.steps_taken;
  return d;
}

// Read-only numpy views: writing into them would corrupt the next step.
template <typename A>
A ReadOnly(A a) {
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

// A numpy array viewing `data` (owned by `owner`, which the array keeps alive).
template <typename T>
py::array_t<T> ArrayView(const T* data, std::vector<ssize_t> shape, const py::object& owner) {
  return ReadOnly(py::array_t<T>(shape, data, owner));
}

// budvln.VecEnv: the C++ VecEnv plus the asynchronous step.
class PyVecEnv {
 public:
  PyVecEnv(const std::string& dataset, const std::string& split, int num_envs, int threads,
           const py::object& config, uint64_t seed, bool dense_reward, double success_reward,
           bool depth, bool oracle)
      : env_(ConfigFrom(config), dataset, split, num_envs, threads, seed,
             VecEnvOptions{dense_reward, success_reward, depth, oracle}) {}

  py::dict Reset(const py::object& self) {
    Idle("reset");
    {
      py::gil_scoped_release release;
      env_.Reset();
    }
    return Observation(self);
  }

  // On the calling thread (no hand-over: a thread started per step cost a
  // fifth of an 8-env step at 64x64; bench/python_env.py).
  py::tuple Step(const py::object& self, const py::object& actions) {
    Idle("step");
    actions_ = Actions(actions);
    {
      py::gil_scoped_release release;
      env_.Step(actions_);
    }
    return Results(self);
  }

  // The step on the object's worker thread, made once and kept.
  void Send(const py::object& actions) {
    Idle("send");
    actions_ = Actions(actions);
    worker_.Start([this] { env_.Step(actions_); });
  }

  py::tuple Recv(const py::object& self) {
    if (!worker_.busy()) throw Error("VecEnv.recv: no send() is pending");
    {
      py::gil_scoped_release release;
      worker_.Wait();  // rethrows the step's Error
    }
    return Results(self);
  }

  int num_envs() const { return env_.num_envs(); }

 private:
  // One thread that runs one job at a time for Send/Recv.
  class Worker {
   public:
    Worker() = default;
    ~Worker() {
      if (!thread_.joinable()) return;
      {
        std::lock_guard<std::mutex> lock(mu_);
        quit_ = true;
      }
      cv_.notify_all();
      thread_.join();
    }
    bool busy() const { return busy_; }
    void Start(std::function<void()> job) {
      if (!thread_.joinable()) thread_ = std::thread([this] { Loop(); });
      {
        std::lock_guard<std::mutex> lock(mu_);
        job_ = std::move(job);
        finished_ = false;
        error_ = nullptr;
      }
      busy_ = true;
      cv_.notify_all();
    }
    void Wait() {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return finished_; });
      busy_ = false;
      if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
    }

   private:
    void Loop() {
      std::unique_lock<std::mutex> lock(mu_);
      for (;;) {
        cv_.wait(lock, [this] { return quit_ || job_; });
        if (quit_) return;
        auto job = std::move(job_);
        job_ = nullptr;
        lock.unlock();
        std::exception_ptr error;
        try {
          job();
        } catch (...) {
          error = std::current_exception();
        }
        lock.lock();
        error_ = error;
        finished_ = true;
        cv_.notify_all();
      }
    }
    std::mutex mu_;
    std::condition_variable cv_;
    std::function<void()> job_;  // guarded by mu_
    bool finished_ = false;      // guarded by mu_
    bool quit_ = false;          // guarded by mu_
    std::exception_ptr error_;   // guarded by mu_
    bool busy_ = false;          // Python's thread only (under the GIL)
    std::thread thread_;
  };

  // The observation, rewards, done flags and infos of the last step.
  py::tuple Results(const py::object& self) {
    const int n = env_.num_envs();
    py::list info;
    for (int i = 0; i < n; ++i) {
      py::dict d;
      if (env_.done()[i]) {
        d = MetricsDict(env_.finished_metrics(i));
        d["episode_id"] = env_.finished_episode(i);
      }
      info.append(d);
    }
    return py::make_tuple(Observation(self), ArrayView(env_.reward().data(), {n}, self),
                          ArrayView(reinterpret_cast<const bool*>(env_.done().data()), {n}, self),
                          info);
  }

  void Idle(const char* what) const {
    if (worker_.busy()) {
      throw Error(fmt::format("VecEnv.{}: a send() is pending; recv() it first", what));
    }
  }

  std::vector<int32_t> Actions(const py::object& actions) const {
    const int n = env_.num_envs();
    py::array a;
    try {
      a = py::array::ensure(actions);
    } catch (const py::error_already_set&) {
    }
    if (!a || a.ndim() != 1 || a.shape(0) != n) {
      throw py::value_error(fmt::format("actions: expected {} integers (one per env), got {}", n,
                                        py::repr(actions).cast<std::string>()));
    }
    if (a.dtype().kind() != 'i' && a.dtype().kind() != 'u') {
      throw py::value_error(fmt::format("actions: expected integers, got dtype {}",
                                        py::str(a.dtype()).cast<std::string>()));
    }
    const auto as_int = a.cast<py::array_t<int64_t, py::array::forcecast>>();
    std::vector<int32_t> out(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const int64_t v = as_int.at(i);
      if (v < 0 || v >= kNumActions) {
        throw py::value_error(fmt::format(
            "actions[{}] is {}: not an action (0 STOP, 1 FORWARD, 2 LEFT, 3 RIGHT)", i, v));
      }
      out[static_cast<size_t>(i)] = static_cast<int32_t>(v);
    }
    return out;
  }

  py::dict Observation(const py::object& self) {
    const ssize_t n = env_.num_envs(), h = env_.height(), w = env_.width();
    py::dict obs;
    obs["rgb"] = ArrayView(env_.rgb().data(), {n, h, w, 3}, self);
    if (!env_.depth().empty()) obs["depth"] = ArrayView(env_.depth().data(), {n, h, w}, self);
    obs["instruction_tokens"] = ArrayView(env_.tokens().data(), {n, env_.max_tokens()}, self);
    py::list text;
    for (int i = 0; i < n; ++i) text.append(env_.instruction(i));
    obs["instruction"] = text;
    obs["oracle_action"] = ArrayView(env_.oracle().data(), {n}, self);
    obs["episode_id"] = ArrayView(env_.episode_ids().data(), {n}, self);
    return obs;
  }

  VecEnv env_;
  std::vector<int32_t> actions_;
  Worker worker_;  // declared last: its thread stops before env_ goes
};

py::dict EpisodeDict(const Episode& e) {
  py::dict d;
  d["episode_id"] = e.episode_id;
  d["trajectory_id"] = e.trajectory_id;
  d["scene_id"] = e.scene_id;
  d["start_position"] = e.start_position;
  d["start_rotation"] = e.start_rotation;
  d["goal_position"] = e.goal_position;
  d["goal_radius"] = e.goal_radius;
  d["geodesic_distance"] = e.geodesic_distance;
  d["reference_path"] = e.reference_path;
  d["instruction_text"] = e.instruction_text;
  d["instruction_tokens"] = e.instruction_tokens;
  d["gt_actions"] = e.gt_actions;
  d["gt_locations"] = e.gt_locations;
  d["gt_forward_steps"] = e.gt_forward_steps;
  return d;
}

// An Episode from a dict of EpisodeDict's keys; a missing or mistyped key is
// a ValueError naming it.
Episode EpisodeFrom(const py::handle& h, size_t index) {
  const py::dict d = h.cast<py::dict>();
  Episode e;
  auto get = [&](const char* key, auto* out) {
    if (!d.contains(key)) {
      throw py::value_error(fmt::format("episodes[{}]: missing key '{}'", index, key));
    }
    try {
      *out = d[key].cast<std::remove_pointer_t<decltype(out)>>();
    } catch (const py::cast_error&) {
      throw py::value_error(fmt::format("episodes[{}]: key '{}' has the wrong type", index, key));
    }
  };
  get("episode_id", &e.episode_id);
  get("trajectory_id", &e.trajectory_id);
  get("scene_id", &e.scene_id);
  get("start_position", &e.start_position);
  get("start_rotation", &e.start_rotation);
  get("goal_position", &e.goal_position);
  get("goal_radius", &e.goal_radius);
  get("geodesic_distance", &e.geodesic_distance);
  get("reference_path", &e.reference_path);
  get("instruction_text", &e.instruction_text);
  get("instruction_tokens", &e.instruction_tokens);
  if (d.contains("gt_actions")) get("gt_actions", &e.gt_actions);
  if (d.contains("gt_locations")) get("gt_locations", &e.gt_locations);
  if (d.contains("gt_forward_steps")) get("gt_forward_steps", &e.gt_forward_steps);
  return e;
}

env::Predictions PredictionsFrom(const py::dict& d) {
  env::Predictions p;
  for (const auto& [k, v] : d) {
    int64_t id = 0;
    try {
      id = std::stoll(py::str(k).cast<std::string>());
    } catch (const std::exception&) {
      throw py::value_error("predictions: key " + py::repr(k).cast<std::string>() +
                            " is not an episode id");
    }
    for (const auto& step : v.cast<py::list>()) {
      const py::dict s = step.cast<py::dict>();
      env::PredictionStep ps;
      ps.position = s["position"].cast<Vec3d>();
      ps.heading = s["heading"].cast<double>();
      ps.stop = s["stop"].cast<bool>();
      p[id].push_back(ps);
    }
  }
  return p;
}

py::dict PredictionsDict(const env::Predictions& p) {
  py::dict d;
  for (const auto& [id, path] : p) {
    py::list steps;
    for (const env::PredictionStep& s : path) {
      py::dict step;
      step["position"] = s.position;
      step["heading"] = s.heading;
      step["stop"] = s.stop;
      steps.append(step);
    }
    d[py::str(std::to_string(id))] = steps;
  }
  return d;
}

}  // namespace
}  // namespace budvln::python

PYBIND11_MODULE(budvln, m) {
  using namespace budvln;
  using namespace budvln::python;
  m.doc() = "budvln: CPU vision-language navigation environments (VLN-CE) and dataset tools";
  m.attr("__version__") = build_info::kVersion;
  py::register_exception<Error>(m, "Error");

  py::class_<PyVecEnv>(m, "VecEnv",
                       "N VLN-CE environments over one dataset split, stepped in parallel")
      .def(py::init<const std::string&, const std::string&, int, int, const py::object&, uint64_t,
                    bool, double, bool, bool>(),
           py::arg("dataset"), py::arg("split"), py::arg("num_envs") = 1, py::arg("threads") = 1,
           py::arg("config") = py::none(), py::arg("seed") = 0, py::arg("dense_reward") = false,
           py::arg("success_reward") = 2.5, py::arg("depth") = true,
           py::arg("oracle_actions") = true)
      .def(
          "reset", [](py::object self) { return self.cast<PyVecEnv&>().Reset(self); },
          "Starts an episode in every env; returns the observations")
      .def(
          "step",
          [](py::object self, py::object actions) {
            return self.cast<PyVecEnv&>().Step(self, actions);
          },
          py::arg("actions"), "One action per env; returns (obs, reward, done, info)")
      .def(
          "send", [](PyVecEnv& env, py::object actions) { env.Send(actions); }, py::arg("actions"),
          "Starts a step with these actions and returns at once")
      .def(
          "recv", [](py::object self) { return self.cast<PyVecEnv&>().Recv(self); },
          "Waits for the step send() started; returns (obs, reward, done, info)")
      .def_property_readonly("num_envs", &PyVecEnv::num_envs);

  m.def(
      "generate",
      [](const std::string& preset, const std::string& out, uint64_t seed, int threads,
         const py::object& config) {
        const config::Config cfg = ConfigFrom(config);
        env::gen::GenerateOptions o;
        o.sizes = env::gen::ReadPreset(cfg, preset);
        o.seed = seed;
        o.gen = env::gen::GenConfigSection().Read(cfg);
        if (threads > 0) o.gen.threads = threads;
        o.env = env::EnvConfigSection().Read(cfg);
        o.navmesh = env::NavMeshConfigSection().Read(cfg);
        o.out_dir = out;
        env::gen::DatasetSummary s;
        {
          py::gil_scoped_release release;
          s = env::gen::GenerateDataset(o);
        }
        py::dict episodes;
        for (const auto& [split, n] : s.episodes) episodes[py::str(env::gen::SplitName(split))] = n;
        py::dict d;
        d["houses"] = s.houses;
        d["episodes"] = episodes;
        d["vocab_size"] = s.vocab_size;
        return d;
      },
      py::arg("preset"), py::arg("out"), py::arg("seed") = 1, py::arg("threads") = 0,
      py::arg("config") = py::none(), "Generates a benchmark preset into `out` (budvln generate)");

  m.def(
      "read_dataset",
      [](const std::string& root, const std::string& split) {
        const env::Dataset d = env::ReadDataset(root, split);
        py::list episodes;
        for (const Episode& e : d.episodes) episodes.append(EpisodeDict(e));
        return episodes;
      },
      py::arg("root"), py::arg("split"), "A VLN-CE split's episodes, as dicts");

  m.def(
      "write_dataset",
      [](const py::list& episodes, const std::string& root, const std::string& split,
         const std::vector<std::string>& vocab) {
        env::Dataset d;
        d.split = split;
        for (size_t i = 0; i < episodes.size(); ++i)
          d.episodes.push_back(EpisodeFrom(episodes[i], i));
        d.has_gt = !d.episodes.empty() && !d.episodes[0].gt_actions.empty();
        if (!vocab.empty()) d.vocab = env::Vocab(vocab);
        env::WriteDataset(d, root);
      },
      py::arg("episodes"), py::arg("root"), py::arg("split"),
      py::arg("vocab") = std::vector<std::string>{},
      "Writes episodes (read_dataset's dicts) as a VLN-CE split");

  m.def(
      "read_predictions",
      [](const std::string& path) { return PredictionsDict(env::ReadPredictions(path)); },
      py::arg("path"), "An R2R leaderboard predictions file");

  m.def(
      "write_predictions",
      [](const py::dict& predictions, const std::string& path) {
        env::WritePredictions(PredictionsFrom(predictions), path);
      },
      py::arg("predictions"), py::arg("path"));

  m.def(
      "evaluate_predictions",
      [](const std::string& root, const std::string& split, const py::object& predictions,
         const py::object& config) {
        const config::Config cfg = ConfigFrom(config);
        const env::EnvConfig ec = env::EnvConfigSection().Read(cfg);
        const env::Dataset d = env::ReadDataset(root, split);
        const env::Predictions p = py::isinstance<py::str>(predictions)
                                       ? env::ReadPredictions(predictions.cast<std::string>())
                                       : PredictionsFrom(predictions.cast<py::dict>());
        env::SceneCache scenes(env::ScenesDirOf(root, ec.scenes_dir),
                               env::NavMeshConfigSection().Read(cfg),
                               env::SceneFrameOf(ec.scene_frame));
        std::map<int64_t, EpisodeMetrics> per;
        {
          py::gil_scoped_release release;
          per = PredictionMetrics(d, p, ec, &scenes);
        }
        env::MetricsTable table;
        py::dict episodes;
        for (const auto& [id, m] : per) {
          table.Add(id, m);
          episodes[py::int_(id)] = MetricsDict(m);
        }
        const env::MeanMetrics mean = table.Mean();
        py::dict means;
        means["episodes"] = mean.episodes;
        for (const env::ReportedMetric& r : env::kReportedMetrics) means[r.name] = mean.*r.mean;
        return py::make_tuple(means, episodes);
      },
      py::arg("root"), py::arg("split"), py::arg("predictions"), py::arg("config") = py::none(),
      "VLN-CE metrics of a predictions file (or dict): (means, per-episode)");

  m.def(
      "render",
      [](const std::string& root, const std::string& scene_id, const std::vector<float>& position,
         float yaw, const py::object& config) {
        if (position.size() != 3) throw py::value_error("position: expected [x, y, z]");
        const config::Config cfg = ConfigFrom(config);
        const env::EnvConfig ec = env::EnvConfigSection().Read(cfg);
        const env::RenderConfig rc = env::RenderConfigSection().Read(cfg);
        env::SceneCache scenes(env::ScenesDirOf(root, ec.scenes_dir),
                               env::NavMeshConfigSection().Read(cfg),
                               env::SceneFrameOf(ec.scene_frame));
        const View v =
            RenderPose(&scenes, scene_id, Pose{{position[0], position[1], position[2]}, yaw}, rc);
        py::array_t<uint8_t> rgb({rc.height, rc.width, 3});
        std::copy(v.rgb.begin(), v.rgb.end(), rgb.mutable_data());
        py::array_t<float> depth({rc.height, rc.width});
        std::copy(v.depth.begin(), v.depth.end(), depth.mutable_data());
        return py::make_tuple(rgb, depth);
      },
      py::arg("root"), py::arg("scene_id"), py::arg("position"), py::arg("yaw"),
      py::arg("config") = py::none(), "One (rgb, depth) view of a dataset's scene");

  m.def(
      "encode_frames",
      [](const std::string& onnx, const py::array_t<uint8_t, py::array::c_style>& frames, int size,
         const std::vector<double>& mean, const std::vector<double>& std, const std::string& output,
         int threads) {
        if (frames.ndim() != 4 || frames.shape(3) != 3) {
          throw py::value_error("frames: expected a uint8 array [n, height, width, 3]");
        }
        if (threads < 1) throw py::value_error("threads: must be >= 1");
        const int n = static_cast<int>(frames.shape(0));
        const int h = static_cast<int>(frames.shape(1)), w = static_cast<int>(frames.shape(2));
        if (size < 0) throw py::value_error("size: must be >= 0 (0: the frames' size)");
        model::EncoderSpec spec;
        spec.onnx = onnx;
        spec.height = size > 0 ? size : h;
        spec.width = size > 0 ? size : w;
        spec.mean = mean;
        spec.std = std;
        spec.output = output;
        const model::OnnxEncoder encoder(spec, h, w);
        const model::Threads pool(threads);
        py::array_t<float> features({n, encoder.dim()});
        {
          const py::gil_scoped_release release;
          encoder.Encode(pool, n, frames.data(), features.mutable_data());
        }
        return features;
      },
      py::arg("onnx"), py::arg("frames"), py::arg("size") = 0,
      py::arg("mean") = model::ModelConfig{}.rgb_encoder_mean,
      py::arg("std") = model::ModelConfig{}.rgb_encoder_std, py::arg("output") = "",
      py::arg("threads") = 1,
      "Features [n, dim] of RGB frames through an ONNX encoder, as budvln's actors compute them "
      "(model.rgb_encoder.*)");
}
