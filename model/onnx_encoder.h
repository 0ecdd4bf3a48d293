// OnnxEncoder: a frozen pretrained visual encoder read from an ONNX file and
// run by OpenCV's DNN module (the way VLN-CE's agents see through frozen
// ResNets). The policy's state GRU is then fed its features instead of the
// policy's own CNN (model.rgb_encoder.*, docs/encoders.md).
//
// Preprocessing, torchvision's convention: an RGB frame (HWC uint8) is
// resized to the encoder's input size when it differs (area averaging when
// shrinking, bilinear when enlarging), scaled to [0, 1], normalised per
// channel as (x - mean[c]) / std[c], and the frames of a call go in as one
// NCHW float batch. The chosen output (the network's last by default) is
// flattened to dim() floats per frame.
//
// Loading checks everything a run needs before it starts: the file exists and
// OpenCV can read every operator in it, the network runs on a [2, 3, H, W]
// batch of the configured size (else on single frames, which some exports
// with a fixed batch dimension need), and the output has the same size for
// every frame. Each failure is an Error of one line naming the file and the
// problem. hash() is the file's FNV-1a 64: checkpoints and weights carry it
// (ParamStore::input_hash), so a policy trained on one encoder's features
// never silently runs on another's.
//
// Threads: OpenCV's DNN runs its loops on OpenCV's own oneTBB arena, whose
// size is process-wide (cv::setNumThreads); the constructor sets it to
// `num_threads` (0 leaves it as it is). Features do not depend on the thread count nor on which
// frames share a batch (tests/model/onnx_encoder_test.cc checks both).
//
// Thread safety: Encode() mutates the network's buffers: one call at a time
// per object (an actor owns one). Distinct objects may run concurrently.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "model/model_config.h"

namespace budvln::model {

struct EncoderSpec {
  std::string onnx;                                  // the file
  int height = 0, width = 0;                         // network input size
  std::vector<double> mean = {0.485, 0.456, 0.406};  // per channel, on [0, 1] values
  std::vector<double> std = {0.229, 0.224, 0.225};
  std::string output;  // layer name; empty: the network's output
};

// The RGB encoder model.rgb_encoder.* describes for frames of the model's
// image size (a size of 0 means the frame's own). `onnx` empty: none.
EncoderSpec RgbEncoderSpec(const ModelConfig& config);

class OnnxEncoder {
 public:
  // Reads and checks the file (see above). frame_height x frame_width is the
  // size of the frames Encode() will get.
  OnnxEncoder(const EncoderSpec& spec, int frame_height, int frame_width, int num_threads);
  ~OnnxEncoder();
  OnnxEncoder(const OnnxEncoder&) = delete;
  OnnxEncoder& operator=(const OnnxEncoder&) = delete;

  int dim() const { return dim_; }
  uint64_t hash() const { return hash_; }
  const EncoderSpec& spec() const { return spec_; }

  // n frames [n, frame_height, frame_width, 3] (RGB, HWC) -> features [n, dim()].
  void Encode(int n, const uint8_t* frames, float* features);

 private:
  void Forward(int n, float* features);

  EncoderSpec spec_;
  int frame_height_, frame_width_;
  int dim_ = 0;
  uint64_t hash_ = 0;
  bool batched_ = true;  // false: the network takes one frame per forward pass
  struct Net;
  std::unique_ptr<Net> net_;
  std::vector<float> blob_;  // [n, 3, height, width]
};

// Fills in what a configured encoder decides about the policy: feature_dim
// becomes the encoder's output size and encoder_hash its file's hash (loads
// and checks the file; a no-op without model.rgb_encoder.onnx). Learner and
// actors call it on the config they build the Policy from.
void ResolveEncoders(ModelConfig* config);
// ModelConfigSection().Read(config), resolved.
ModelConfig ReadModelConfig(const config::Config& config);

}  // namespace budvln::model
