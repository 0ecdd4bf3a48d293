// OnnxEncoder: a frozen pretrained visual encoder read from an ONNX file and
// run by OpenCV's DNN module (the way VLN-CE's agents see through frozen
// ResNets). The policy's state GRU is then fed its features instead of the
// policy's own CNN (model.rgb_encoder.*, docs/encoders.md).
//
// Preprocessing, torchvision's convention: an RGB frame (HWC uint8) is
// resized to the encoder's input size when it differs (area averaging when
// shrinking, bilinear when enlarging), scaled to [0, 1], normalised per
// channel as (x - mean[c]) / std[c], and fed as one [1, 3, H, W] float
// input (see Threads). The chosen output (the network's last by default) is
// flattened to dim() floats per frame.
//
// Loading checks everything a run needs before it starts: the file exists and
// OpenCV can read every operator in it, the network runs on a [1, 3, H, W]
// input of the configured size (so exports with a fixed batch dimension of
// 1 work too), and its output is one float vector. Each failure is an Error
// of one line naming the file and the problem. hash() is the file's FNV-1a
// 64: checkpoints and weights carry it (ParamStore::input_hash), so a policy
// trained on one encoder's features never silently runs on another's.
//
// Threads: each frame is its own forward pass (kChunk = 1), so its features
// are a function of the frame alone; frames run in parallel over the
// caller's Threads, each on a copy of the network (made as threads need
// them, from the file's bytes kept in memory) computing on that thread alone:
// OpenCV's own threading and OpenBLAS's (which OpenCV's products use) are
// switched off, process-wide (cv::setNumThreads(1), BlasSerial()). On 2
// cores this ran 1.5x the frames/s of OpenCV's own parallel loops over one
// batch (docs/benchmarks.md, "encoder"). Features do not depend on the thread
// count nor on which frames share a call (tests/python/test_encoder.py
// checks both, bitwise).
//
// Thread safety: Encode() may run concurrently from several threads (the
// copies are handed out under a lock). Memory: one copy of the weights per
// thread that encodes at once.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "model/model_config.h"
#include "model/threads.h"

namespace budvln::model {

struct EncoderSpec {
  std::string onnx;           // the file
  int height = 0, width = 0;  // network input size
  std::vector<double> mean;   // per channel (3), on [0, 1] values
  std::vector<double> std;    // per channel (3), after the mean
  std::string output;         // layer name; empty: the network's output
};

// The RGB encoder model.rgb_encoder.* describes for frames of the model's
// image size (a size of 0 means the frame's own). `onnx` empty: none.
EncoderSpec RgbEncoderSpec(const ModelConfig& config);

class OnnxEncoder {
 public:
  static constexpr int kChunk = 1;  // frames per forward pass (see above)

  // Reads and checks the file (see above). frame_height x frame_width is the
  // size of the frames Encode() will get.
  OnnxEncoder(const EncoderSpec& spec, int frame_height, int frame_width);
  ~OnnxEncoder();
  OnnxEncoder(const OnnxEncoder&) = delete;
  OnnxEncoder& operator=(const OnnxEncoder&) = delete;

  int dim() const { return dim_; }
  uint64_t hash() const { return hash_; }
  const EncoderSpec& spec() const { return spec_; }

  // n frames [n, frame_height, frame_width, 3] (RGB, HWC) -> features [n, dim()].
  void Encode(const Threads& th, int n, const uint8_t* frames, float* features) const;

 private:
  struct Net;  // one copy of the network and its input buffer
  std::unique_ptr<Net> NewNet() const;
  std::unique_ptr<Net> TakeNet() const;
  void ReturnNet(std::unique_ptr<Net> net) const;
  // The frames' normalised NCHW batch into net's input, then its forward pass.
  void EncodeChunk(Net* net, int n, const uint8_t* frames, float* features) const;
  // Runs net on its input of n frames; returns the features per frame, which
  // it writes unless `features` is null (the probe).
  int Forward(Net* net, int n, float* features) const;

  EncoderSpec spec_;
  int frame_height_, frame_width_;
  std::string bytes_;  // the file, for more copies
  int dim_ = 0;
  uint64_t hash_ = 0;
  mutable std::mutex mutex_;
  mutable std::vector<std::unique_ptr<Net>> free_;  // guarded by mutex_
};

// Fills in what a configured encoder decides about the policy: feature_dim
// becomes the encoder's output size and encoder_hash its file's hash. Loads
// and checks the file and returns the encoder, for frames of the model's
// image size (null without model.rgb_encoder.onnx): actors of one process
// share it (ActorCore's `encoder`), so the file is read once per process.
// Learner and actors call it on the config they build the Policy from.
std::shared_ptr<const OnnxEncoder> ResolveEncoders(ModelConfig* config);
// ModelConfigSection().Read(config), resolved; the encoder into *encoder
// when given.
ModelConfig ReadModelConfig(const config::Config& config,
                            std::shared_ptr<const OnnxEncoder>* encoder = nullptr);

}  // namespace budvln::model
