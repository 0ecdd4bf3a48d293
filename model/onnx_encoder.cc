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
#include "model/gemm.h"

namespace budvln::model {

struct OnnxEncoder::Net {
  cv::dnn::Net net;
  std::vector<float> blob;  // [n, 3, height, width]
  cv::Mat resized;          // one frame at the network's size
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

OnnxEncoder::OnnxEncoder(const EncoderSpec& spec, int frame_height, int frame_width)
    : spec_(spec), frame_height_(frame_height), frame_width_(frame_width) {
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
  bytes_ = ReadFile(file);
  hash_ = HashName(bytes_);
  // OpenCV logs each failed node at ERROR level before throwing; the thrown
  // message says the same, once. Its threads: see the header.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  cv::setNumThreads(1);
  BlasSerial();
  std::unique_ptr<Net> net;
  try {
    net = NewNet();
  } catch (const cv::Exception& e) {
    Fail("{}: OpenCV's DNN module cannot read this ONNX file: {}", file, What(e));
  }
  if (!spec_.output.empty()) {
    const auto names = net->net.getLayerNames();
    if (std::find(names.begin(), names.end(), spec_.output) == names.end()) {
      Fail("{}: no layer named '{}' (the encoder's output)", file, spec_.output);
    }
  }
  // Probe: one forward pass on a zero chunk, which also gives the output size.
  try {
    net->blob.assign(size_t(kChunk) * 3 * spec_.height * spec_.width, 0.f);
    dim_ = Forward(net.get(), kChunk, nullptr);
  } catch (const cv::Exception& e) {
    Fail("{}: the network does not run on a [{}, 3, {}, {}] input: {}", file, kChunk, spec_.height,
         spec_.width, What(e));
  }
  ReturnNet(std::move(net));
  spdlog::info("visual encoder {}: {}x{} RGB -> {} features (hash {:016x})", file, spec_.height,
               spec_.width, dim_, hash_);
}

OnnxEncoder::~OnnxEncoder() = default;

std::unique_ptr<OnnxEncoder::Net> OnnxEncoder::NewNet() const {
  auto net = std::make_unique<Net>();
  net->net = cv::dnn::readNetFromONNX(bytes_.data(), bytes_.size());
  if (net->net.empty()) Fail("{}: the ONNX file holds no network", spec_.onnx);
  net->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}

std::unique_ptr<OnnxEncoder::Net> OnnxEncoder::TakeNet() const {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!free_.empty()) {
      std::unique_ptr<Net> net = std::move(free_.back());
      free_.pop_back();
      return net;
    }
  }
  return NewNet();  // read once already: cannot fail now but for memory
}

void OnnxEncoder::ReturnNet(std::unique_ptr<Net> net) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  free_.push_back(std::move(net));
}

int OnnxEncoder::Forward(Net* net, int n, float* features) const {
  const int shape[4] = {n, 3, spec_.height, spec_.width};
  const cv::Mat input(4, shape, CV_32F, net->blob.data());
  net->net.setInput(input);
  const cv::Mat out = spec_.output.empty() ? net->net.forward() : net->net.forward(spec_.output);
  if (out.dims < 1 || out.size[0] != n || out.type() != CV_32F) {
    Fail("{}: the encoder's output is not one float vector per frame", spec_.onnx);
  }
  const int d = static_cast<int>(out.total() / size_t(n));
  if (features == nullptr) return d;  // the probe
  if (d != dim_) Fail("{}: the encoder's output size changed ({} then {})", spec_.onnx, dim_, d);
  const cv::Mat flat = out.isContinuous() ? out : out.clone();
  std::copy_n(flat.ptr<float>(), size_t(n) * dim_, features);
  return d;
}

void OnnxEncoder::EncodeChunk(Net* net, int n, const uint8_t* frames, float* features) const {
  const int h = spec_.height, w = spec_.width;
  const size_t plane = size_t(h) * w;
  net->blob.resize(size_t(n) * 3 * plane);
  float scale[3], shift[3];  // (x / 255 - mean) / std = x * scale + shift
  for (int c = 0; c < 3; ++c) {
    scale[c] = static_cast<float>(1.0 / (255.0 * spec_.std[c]));
    shift[c] = static_cast<float>(-spec_.mean[c] / spec_.std[c]);
  }
  const bool resize = h != frame_height_ || w != frame_width_;
  const int interp = (h < frame_height_ || w < frame_width_) ? cv::INTER_AREA : cv::INTER_LINEAR;
  for (int i = 0; i < n; ++i) {
    const uint8_t* src = frames + size_t(i) * frame_height_ * frame_width_ * 3;
    if (resize) {
      // A read-only view (cv::Mat takes non-const data).
      // NOLINTNEXTLINE(cppcoreguidelines-pro-type-const-cast)
      const cv::Mat frame(frame_height_, frame_width_, CV_8UC3, const_cast<uint8_t*>(src));
      cv::resize(frame, net->resized, cv::Size(w, h), 0, 0, interp);
      src = net->resized.ptr<uint8_t>();
    }
    float* dst = net->blob.data() + size_t(i) * 3 * plane;
    for (size_t p = 0; p < plane; ++p) {
      for (int c = 0; c < 3; ++c) dst[c * plane + p] = float(src[3 * p + c]) * scale[c] + shift[c];
    }
  }
  try {
    Forward(net, n, features);
  } catch (const cv::Exception& e) {
    Fail("{}: the encoder failed on {} frames: {}", spec_.onnx, n, What(e));
  }
}

void OnnxEncoder::Encode(const Threads& th, int n, const uint8_t* frames, float* features) const {
  if (n <= 0) return;
  const int chunks = (n + kChunk - 1) / kChunk;
  const size_t frame_bytes = size_t(frame_height_) * frame_width_ * 3;
  th.For(chunks, [&](int64_t c) {
    const int first = static_cast<int>(c) * kChunk, count = std::min(kChunk, n - first);
    std::unique_ptr<Net> net = TakeNet();
    EncodeChunk(net.get(), count, frames + size_t(first) * frame_bytes,
                features + size_t(first) * dim_);
    ReturnNet(std::move(net));
  });
}

std::shared_ptr<const OnnxEncoder> ResolveEncoders(ModelConfig* config) {
  if (config->rgb_encoder_onnx.empty()) return nullptr;
  auto encoder = std::make_shared<const OnnxEncoder>(RgbEncoderSpec(*config), config->image_height,
                                                     config->image_width);
  config->feature_dim = encoder->dim();
  config->encoder_hash = encoder->hash();
  return encoder;
}

ModelConfig ReadModelConfig(const config::Config& config,
                            std::shared_ptr<const OnnxEncoder>* encoder) {
  ModelConfig c = ModelConfigSection().Read(config);
  auto loaded = ResolveEncoders(&c);
  if (encoder != nullptr) *encoder = std::move(loaded);
  return c;
}

}  // namespace budvln::model
