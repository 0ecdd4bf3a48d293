// `budvln render`: one frame of a scene to a PNG, or an episode to a video
// with its instruction overlaid: along its reference path, or along the path
// an agent took (--predictions, the VLN-CE predictions file an evaluation
// writes). --strip also writes K evenly spaced frames side by side.
//
//   budvln render --scene S.glb --pose x,y,z,yaw_deg [--backend embree|osmesa]
//                 [--size WxH] --out F.png [--depth-out D.png]
//   budvln render --dataset ROOT --split S --episode ID [--scene S.glb]
//                 [--predictions P.json] [--size WxH] [--fps N]
//                 [--video F.mp4|F.avi] [--strip F.png [--strip-frames K]]
//
// --scene demo draws the renderer's 10-room demo house (env/render/demo_house.h).
// Without --scene the episode's scene_id is read under env.scenes_dir.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "apps/cli.h"
#include "core/error.h"
#include "env/dataset.h"
#include "env/env_config.h"
#include "env/render/demo_house.h"
#include "env/render/image_io.h"
#include "env/render/render_config.h"
#include "env/render/renderer.h"
#include "env/render/video.h"
#include "env/scene_io.h"

namespace budvln::apps {
namespace {

constexpr char kDemoScene[] = "demo";
constexpr double kDefaultFps = 10.0;

struct RenderArgs {
  ConfigArgs config;
  std::string scene;
  std::string pose;
  std::string backend;
  std::string size;
  std::string out;
  std::string depth_out;
  std::string dataset;
  std::string split = "val_seen";
  int64_t episode = -1;
  std::string video;
  double fps = kDefaultFps;
  std::string predictions;
  std::string strip;
  int strip_frames = 8;
};

// "a,b,c,d" -> numbers; throws Error naming the option.
std::vector<double> ParseNumbers(const std::string& text, const char* option, size_t count) {
  std::vector<double> values;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string part =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    try {
      size_t used = 0;
      values.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      Fail("{} '{}': '{}' is not a number", option, text, part);
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (values.size() != count) {
    Fail("{} '{}': expected {} comma-separated numbers", option, text, count);
  }
  return values;
}

void ApplySize(const std::string& size, env::RenderConfig* rc) {
  if (size.empty()) return;
  const size_t x = size.find('x');
  if (x == std::string::npos) Fail("--size '{}': expected WxH, e.g. 224x224", size);
  try {
    size_t a = 0, b = 0;
    const std::string w = size.substr(0, x), h = size.substr(x + 1);
    rc->width = std::stoi(w, &a);
    rc->height = std::stoi(h, &b);
    if (a != w.size() || b != h.size()) throw std::invalid_argument(size);
  } catch (const std::exception&) {
    Fail("--size '{}': expected WxH, e.g. 224x224", size);
  }
}

std::shared_ptr<const env::Scene> LoadSceneArg(const std::string& scene, const env::EnvConfig& ec) {
  if (scene == kDemoScene) return std::make_shared<const env::Scene>(env::DemoHouse({}));
  return std::make_shared<const env::Scene>(
      env::LoadScene(scene, env::SceneFrameOf(ec.scene_frame)));
}

void RenderStill(const RenderArgs& a, const env::RenderConfig& rc, const env::EnvConfig& ec) {
  if (a.scene.empty()) Fail("render: --scene is required with --pose");
  if (a.out.empty() && a.depth_out.empty())
    Fail("render: give --out F.png and/or --depth-out D.png");
  const auto p = ParseNumbers(a.pose, "--pose", 4);
  Pose pose;
  pose.position = {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])};
  pose.yaw = static_cast<float>(p[3] * std::numbers::pi / 180.0);
  auto renderer = env::MakeRenderer(rc, env::SharedRenderScene(LoadSceneArg(a.scene, ec)));
  std::vector<uint8_t> rgb(renderer->rgb_size());
  std::vector<float> depth(renderer->depth_size());
  const auto t0 = std::chrono::steady_clock::now();
  renderer->Render(pose, rgb, depth);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!a.out.empty()) env::WritePng(a.out, rgb, rc.width, rc.height);
  if (!a.depth_out.empty()) {
    env::WritePng(a.depth_out, env::DepthToRgb(depth, static_cast<float>(rc.max_depth_m)), rc.width,
                  rc.height);
  }
  std::printf("%s: %dx%d, %s, %.3f ms\n", a.out.empty() ? a.depth_out.c_str() : a.out.c_str(),
              rc.width, rc.height, rc.backend.c_str(), ms);
}

// The poses of the agent of `predictions` in `episode`: one per step.
std::vector<Pose> AgentPoses(const std::string& predictions, const Episode& episode) {
  const env::Predictions p = env::ReadPredictions(predictions);
  const auto it = p.find(episode.episode_id);
  if (it == p.end() || it->second.empty()) {
    Fail("{}: no path of episode {}", predictions, episode.episode_id);
  }
  std::vector<Pose> poses;
  for (const env::PredictionStep& s : it->second) {
    Pose pose;
    pose.position = {static_cast<float>(s.position[0]), static_cast<float>(s.position[1]),
                     static_cast<float>(s.position[2])};
    pose.yaw = static_cast<float>(s.heading);
    poses.push_back(pose);
  }
  return poses;
}

// `count` frames at evenly spaced poses (first and last included), side by
// side with a 2-pixel white gap, as one PNG.
void WriteStrip(env::Renderer* renderer, const std::vector<Pose>& poses, int count, int width,
                int height, const std::string& path) {
  count = std::min<int>(count, static_cast<int>(poses.size()));
  const int gap = 2, strip_width = count * width + (count - 1) * gap;
  std::vector<uint8_t> strip(size_t(strip_width) * height * 3, 255), rgb(renderer->rgb_size());
  for (int k = 0; k < count; ++k) {
    const size_t i = count == 1 ? 0 : size_t(k) * (poses.size() - 1) / size_t(count - 1);
    renderer->Render(poses[i], rgb, {});
    for (int y = 0; y < height; ++y) {
      std::copy_n(&rgb[size_t(y) * width * 3], size_t(width) * 3,
                  &strip[(size_t(y) * strip_width + size_t(k) * (width + gap)) * 3]);
    }
  }
  env::WritePng(path, strip, strip_width, height);
  std::printf("%s: %d frames of %dx%d (steps 0..%zu)\n", path.c_str(), count, width, height,
              poses.size() - 1);
}

void RenderVideo(const RenderArgs& a, const env::RenderConfig& rc, const env::EnvConfig& ec) {
  if (a.dataset.empty() || a.episode < 0) {
    Fail("render: --video and --strip need --dataset ROOT, --split and --episode ID");
  }
  if (a.strip_frames < 1) Fail("render: --strip-frames {}: must be at least 1", a.strip_frames);
  const env::Dataset dataset = env::ReadDataset(a.dataset, a.split);
  const Episode* episode = dataset.Find(a.episode);
  if (episode == nullptr) {
    Fail("{}: split '{}' has no episode {}", a.dataset, a.split, a.episode);
  }
  const std::string scene_path =
      a.scene.empty() ? ec.scenes_dir + "/" + episode->scene_id : a.scene;
  auto renderer = env::MakeRenderer(rc, env::SharedRenderScene(LoadSceneArg(scene_path, ec)));
  const std::vector<Pose> poses =
      a.predictions.empty() ? env::PosesAlongPath(episode->reference_path,
                                                  env::YawOfQuaternion(episode->start_rotation),
                                                  ec.forward_step_m, ec.turn_deg)
                            : AgentPoses(a.predictions, *episode);
  if (!a.strip.empty()) {
    WriteStrip(renderer.get(), poses, a.strip_frames, rc.width, rc.height, a.strip);
  }
  if (a.video.empty()) return;
  env::VideoFile video(a.video, rc.width, rc.height, a.fps);
  std::vector<uint8_t> rgb(renderer->rgb_size());
  for (const Pose& pose : poses) {
    renderer->Render(pose, rgb, {});
    env::OverlayText(rgb, rc.width, rc.height, episode->instruction_text);
    video.Write(rgb);
  }
  video.Close();
  std::printf("%s: episode %lld, %zu frames of %dx%d at %.1f fps (%s, %s)\n", a.video.c_str(),
              static_cast<long long>(a.episode), poses.size(), rc.width, rc.height, a.fps,
              a.predictions.empty() ? "reference path" : "agent path", rc.backend.c_str());
}

void Run(const RenderArgs& a) {
  const config::Config cfg = LoadConfig(a.config);
  env::RenderConfig rc = env::RenderConfigSection().Read(cfg);
  const env::EnvConfig ec = env::EnvConfigSection().Read(cfg);
  if (!a.backend.empty()) rc.backend = a.backend;
  ApplySize(a.size, &rc);
  env::ValidateRenderConfig(rc);
  if (!a.video.empty() || !a.strip.empty()) {
    RenderVideo(a, rc, ec);
  } else if (!a.pose.empty()) {
    RenderStill(a, rc, ec);
  } else {
    Fail("render: give --pose (a still), or --video and/or --strip (an episode)");
  }
}

}  // namespace

void RegisterRenderCommand(CLI::App* app) {
  auto* cmd = app->add_subcommand(
      "render",
      "Render a scene from a pose to PNG, or an episode (reference or agent path) to a "
      "video and a frame strip");
  static RenderArgs args;
  AddConfigOptions(cmd, &args.config);
  cmd->add_option("--scene", args.scene, "Scene .glb (or 'demo': the 10-room demo house)");
  cmd->add_option("--pose", args.pose,
                  "x,y,z,yaw: feet position (m) and yaw in degrees (0 faces -Z, + turns left)");
  cmd->add_option("--backend", args.backend, "embree or osmesa (default: render.backend)");
  cmd->add_option("--size", args.size, "WxH (default: render.width x render.height)");
  cmd->add_option("--out", args.out, "PNG of the RGB frame");
  cmd->add_option("--depth-out", args.depth_out, "PNG of the depth (black 0 m, white max depth)");
  cmd->add_option("--dataset", args.dataset, "Video: dataset root (VLN-CE layout)");
  cmd->add_option("--split", args.split, "Video: split")->capture_default_str();
  cmd->add_option("--episode", args.episode, "Video: episode id");
  cmd->add_option("--video", args.video,
                  "Video file (.mp4 or .avi) of the episode (reference path, or --predictions)");
  cmd->add_option("--fps", args.fps, "Video frame rate")->capture_default_str();
  cmd->add_option("--predictions", args.predictions,
                  "Follow the agent of this predictions file (an evaluation's "
                  "predictions_<tag>_<split>.json) instead of the reference path");
  cmd->add_option("--strip", args.strip, "PNG of --strip-frames evenly spaced frames in a row");
  cmd->add_option("--strip-frames", args.strip_frames, "Frames in the --strip PNG")
      ->capture_default_str();
  cmd->callback([] { Run(args); });
}

}  // namespace budvln::apps
