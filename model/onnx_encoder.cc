#include "model/onnx_encoder.h"

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/log.h"
#include "core/rng.h"
#include "core/run_dir.h"

namespace budvln::model {

struct OnnxEncoder::Net {
  cv::dnn::Net net;
};

namespace {

// OpenCV's message without its source location, on one line.
std::string What(const cv::Exception& e) { return e.err.empty() ? std::string(e.what()) : e.err; }

}  // namespace

EncoderSpec RgbEncoderSpec(const ModelConfig& config) {
  EncoderSpec s;
  s.onnx = config.rgb_encoder_onnx;
  s.height = config.rgb_encoder_size > 0 ? config.rgb_encoder_size : config.image_height;
  s.width = config.rgb_encoder_size > 0 ? config.rgb_encoder_size : config.image_width;
  s.mean = config.rgb_encoder_mean;
  s.std = config.rgb_encoder_std;
  s.output = config.rgb_encoder_output;
  return s;
}

OnnxEncoder::OnnxEncoder(const EncoderSpec& spec, int frame_height, int frame_width,
                         int num_threads)
    : spec_(spec),
      frame_height_(frame_height),
      frame_width_(frame_width),
      net_(std::make_unique<Net>()) {
  const std::string& file = spec_.onnx;
  if (spec_.mean.size() != 3 || spec_.std.size() != 3) {
    Fail("{}: the encoder's mean and std need 3 values each (RGB), got {} and {}", file,
         spec_.mean.size(), spec_.std.size());
  }
  for (double s : spec_.std) {
    if (!(s > 0)) Fail("{}: the encoder's std values must be > 0", file);
  }
  BUDVLN_CHECK(spec_.height > 0 && spec_.width > 0 && frame_height > 0 && frame_width > 0);
  if (!std::filesystem::is_regular_file(file)) Fail("{}: no such encoder file", file);
  const std::string bytes = ReadFile(file);
  hash_ = HashName(bytes);
  // OpenCV logs each failed node at ERROR level before throwing; the thrown
  // message says the same, once.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  if (num_threads > 0) cv::setNumThreads(num_threads);
  try {
    net_->net = cv::dnn::readNetFromONNX(bytes.data(), bytes.size());
  } catch (const cv::Exception& e) {
    Fail("{}: OpenCV's DNN module cannot read this ONNX file: {}", file, What(e));
  }
  if (net_->net.empty()) Fail("{}: the ONNX file holds no network", file);
  net_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  if (!spec_.output.empty()) {
    const auto names = net_->net.getLayerNames();
    if (std::find(names.begin(), names.end(), spec_.output) == names.end()) {
      Fail("{}: no layer named '{}' (the encoder's output)", file, spec_.output);
    }
  }
  // Probe: a batch of two frames, else single frames.
  auto run = [&](int n) {
    blob_.assign(size_t(n) * 3 * spec_.height * spec_.width, 0.f);
    Forward(n, nullptr);
  };
  try {
    run(2);
  } catch (const cv::Exception&) {
    try {
      batched_ = false;
      run(1);
      spdlog::info("{}: the network takes one frame at a time (a fixed batch dimension)", file);
    } catch (const cv::Exception& e) {
      Fail("{}: the network does not run on a [1, 3, {}, {}] input: {}", file, spec_.height,
           spec_.width, What(e));
    }
  }
  spdlog::info("visual encoder {}: {}x{} RGB -> {} features (hash {:016x})", file, spec_.height,
               spec_.width, dim_, hash_);
}

OnnxEncoder::~OnnxEncoder() = default;

void OnnxEncoder::Forward(int n, float* features) {
  if (!batched_ && n > 1) {
    const size_t per = size_t(3) * spec_.height * spec_.width;
    std::vector<float> all(std::move(blob_));
    for (int i = 0; i < n; ++i) {
      blob_.assign(all.begin() + static_cast<std::ptrdiff_t>(i * per),
                   all.begin() + static_cast<std::ptrdiff_t>((i + 1) * per));
      Forward(1, features ? features + size_t(i) * dim_ : nullptr);
    }
    blob_ = std::move(all);
    return;
  }
  const int shape[4] = {n, 3, spec_.height, spec_.width};
  const cv::Mat input(4, shape, CV_32F, blob_.data());
  net_->net.setInput(input);
  const cv::Mat out = spec_.output.empty() ? net_->net.forward() : net_->net.forward(spec_.output);
  if (out.dims < 1 || out.size[0] != n || out.type() != CV_32F) {
    Fail("{}: the encoder's output is not one float vector per frame", spec_.onnx);
  }
  const int d = static_cast<int>(out.total() / size_t(n));
  if (dim_ == 0) dim_ = d;
  if (d != dim_) Fail("{}: the encoder's output size changed ({} then {})", spec_.onnx, dim_, d);
  if (features) {
    const cv::Mat flat = out.isContinuous() ? out : out.clone();
    std::copy_n(flat.ptr<float>(), size_t(n) * dim_, features);
  }
}

void OnnxEncoder::Encode(int n, const uint8_t* frames, float* features) {
  if (n <= 0) return;
  const int h = spec_.height, w = spec_.width;
  const size_t plane = size_t(h) * w;
  blob_.resize(size_t(n) * 3 * plane);
  float scale[3], shift[3];  // (x / 255 - mean) / std = x * scale + shift
  for (int c = 0; c < 3; ++c) {
    scale[c] = static_cast<float>(1.0 / (255.0 * spec_.std[c]));
    shift[c] = static_cast<float>(-spec_.mean[c] / spec_.std[c]);
  }
  const bool resize = h != frame_height_ || w != frame_width_;
  const int interp = (h < frame_height_ || w < frame_width_) ? cv::INTER_AREA : cv::INTER_LINEAR;
  cv::Mat resized;
  for (int i = 0; i < n; ++i) {
    const uint8_t* src = frames + size_t(i) * frame_height_ * frame_width_ * 3;
    if (resize) {
      // NOLINTNEXTLINE(cppcoreguidelines-pro-type-const-cast): cv::Mat views are non-const; read
      // only
      const cv::Mat frame(frame_height_, frame_width_, CV_8UC3, const_cast<uint8_t*>(src));
      cv::resize(frame, resized, cv::Size(w, h), 0, 0, interp);
      src = resized.ptr<uint8_t>();
    }
    float* dst = blob_.data() + size_t(i) * 3 * plane;
    for (size_t p = 0; p < plane; ++p) {
      for (int c = 0; c < 3; ++c) dst[c * plane + p] = float(src[3 * p + c]) * scale[c] + shift[c];
    }
  }
  try {
    Forward(n, features);
  } catch (const cv::Exception& e) {
    Fail("{}: the encoder failed on a batch of {} frames: {}", spec_.onnx, n, What(e));
  }
}

void ResolveEncoders(ModelConfig* config) {
  if (config->rgb_encoder_onnx.empty()) return;
  const OnnxEncoder encoder(RgbEncoderSpec(*config), config->image_height, config->image_width, 0);
  config->feature_dim = encoder.dim();
  config->encoder_hash = encoder.hash();
}

}  // namespace budvln::model

namespace budvln::model {

ModelConfig ReadModelConfig(const config::Config& config) {
  ModelConfig c = ModelConfigSection().Read(config);
  ResolveEncoders(&c);
  return c;
}

}  // namespace budvln::model
