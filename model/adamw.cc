#include "model/adamw.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/rng.h"

namespace budvln::model {
namespace {
constexpr int64_t kChunk = 1 << 14;
constexpr double kPi = 3.14159265358979323846;
}  // namespace

AdamWOptions AdamWOptionsFrom(const ModelConfig& c, double lr, int total_steps) {
  AdamWOptions o;
  o.lr = lr;
  o.beta1 = c.beta1;
  o.beta2 = c.beta2;
  o.eps = c.adam_eps;
  o.weight_decay = c.weight_decay;
  o.grad_clip_norm = c.grad_clip_norm;
  if (c.lr_schedule == "constant") {
    o.schedule = LrSchedule::kConstant;
  } else if (c.lr_schedule == "warmup") {
    o.schedule = LrSchedule::kWarmup;
  } else if (c.lr_schedule == "cosine") {
    o.schedule = LrSchedule::kCosine;
  } else {
    Fail("model.optim.lr_schedule: unknown schedule '{}'", c.lr_schedule);
  }
  o.warmup_steps = c.warmup_steps;
  o.total_steps = total_steps;
  o.min_lr_ratio = c.min_lr_ratio;
  return o;
}

double LearningRate(const AdamWOptions& o, int64_t step) {
  if (o.schedule == LrSchedule::kConstant) return o.lr;
  if (step < o.warmup_steps) return o.lr * double(step + 1) / o.warmup_steps;
  if (o.schedule == LrSchedule::kWarmup) return o.lr;
  const int64_t span = std::max<int64_t>(1, o.total_steps - o.warmup_steps);
  const double progress = std::min(1.0, double(step - o.warmup_steps) / span);
  const double floor = o.min_lr_ratio * o.lr;
  return floor + (o.lr - floor) * 0.5 * (1.0 + std::cos(kPi * progress));
}

double GradNorm(const Threads& th, std::span<const float> g) {
  const int64_t n = static_cast<int64_t>(g.size());
  const int64_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<double> partial(chunks, 0.0);
  th.For(chunks, [&](int64_t c) {
    double s = 0;
    const int64_t end = std::min(n, (c + 1) * kChunk);
    for (int64_t i = c * kChunk; i < end; ++i) s += double(g[i]) * g[i];
    partial[c] = s;
  });
  double total = 0;
  for (double s : partial) total += s;
  return std::sqrt(total);
}

AdamW::AdamW(const AdamWOptions& options, const ParamStore<float>& params)
    : options_(options),
      layout_version_(params.layout_version()),
      layout_hash_(params.LayoutHash()) {
  const int64_t n = params.num_trainable();
  m_.assign(n, 0.f);
  v_.assign(n, 0.f);
  decay_.assign(n, 0);
  for (const TensorSpec& t : params.tensors()) {
    if (!params.trainable(t.group) || !t.decay) continue;
    std::fill_n(decay_.begin() + t.offset, t.size, 1);
  }
}

StepReport AdamW::Step(const Threads& th, ParamStore<float>* params, std::span<const float> grads) {
  BUDVLN_CHECK_EQ(params->layout_version(), layout_version_)
      << "the parameter layout changed; make a new optimizer";
  BUDVLN_CHECK_EQ(static_cast<int64_t>(grads.size()), params->size());
  const int64_t n = params->num_trainable();
  StepReport report;
  report.grad_norm = GradNorm(th, grads.first(n));
  report.lr = LearningRate(options_, step_);
  if (!std::isfinite(report.grad_norm)) {
    report.step = step_;
    return report;
  }
  double clip = 1.0;
  if (options_.grad_clip_norm > 0 && report.grad_norm > options_.grad_clip_norm) {
    clip = options_.grad_clip_norm / report.grad_norm;
  }
  ++step_;
  const float b1 = float(options_.beta1), b2 = float(options_.beta2);
  const float c1 = float(1.0 / (1.0 - std::pow(options_.beta1, double(step_))));
  const float c2 = float(1.0 / (1.0 - std::pow(options_.beta2, double(step_))));
  const float lr = float(report.lr), eps = float(options_.eps);
  const float wd = float(options_.weight_decay), scale = float(clip);
  float* p = params->trainable_values().data();
  const int64_t chunks = (n + kChunk - 1) / kChunk;
  th.For(chunks, [&](int64_t c) {
    const int64_t end = std::min(n, (c + 1) * kChunk);
    for (int64_t i = c * kChunk; i < end; ++i) {
      const float g = grads[i] * scale;
      m_[i] = b1 * m_[i] + (1 - b1) * g;
      v_[i] = b2 * v_[i] + (1 - b2) * g * g;
      const float update = (m_[i] * c1) / (std::sqrt(v_[i] * c2) + eps);
      p[i] -= lr * (update + (decay_[i] ? wd * p[i] : 0.f));
    }
  });
  report.applied = true;
  report.step = step_;
  return report;
}

namespace {

constexpr char kStateMagic[8] = {'B', 'U', 'D', 'V', 'L', 'N', 'O', 'P'};
constexpr uint32_t kStateVersion = 1;

template <typename V>
void PutRaw(std::string* out, const V* v, size_t count) {
  out->append(reinterpret_cast<const char*>(v), sizeof(V) * count);
}

}  // namespace

std::string AdamW::SerializeState() const {
  std::string out(kStateMagic, sizeof(kStateMagic));
  const int64_t n = static_cast<int64_t>(m_.size());
  PutRaw(&out, &kStateVersion, 1);
  PutRaw(&out, &layout_hash_, 1);
  PutRaw(&out, &step_, 1);
  PutRaw(&out, &n, 1);
  PutRaw(&out, m_.data(), m_.size());
  PutRaw(&out, v_.data(), v_.size());
  const uint64_t checksum = HashName(out);
  PutRaw(&out, &checksum, 1);
  return out;
}

void AdamW::RestoreState(std::string_view bytes, const std::string& source) {
  const int64_t n = static_cast<int64_t>(m_.size());
  const size_t header = sizeof(kStateMagic) + sizeof(uint32_t) + 3 * sizeof(int64_t);
  const size_t expected = header + 2 * sizeof(float) * static_cast<size_t>(n) + sizeof(uint64_t);
  if (bytes.size() < header || std::memcmp(bytes.data(), kStateMagic, sizeof(kStateMagic)) != 0) {
    Fail("{}: not an optimizer state file", source);
  }
  auto get = [&](size_t offset, auto* v) { std::memcpy(v, bytes.data() + offset, sizeof(*v)); };
  uint32_t version = 0;
  uint64_t layout = 0;
  int64_t step = 0, count = 0;
  size_t at = sizeof(kStateMagic);
  get(at, &version);
  at += sizeof(version);
  get(at, &layout);
  at += sizeof(layout);
  get(at, &step);
  at += sizeof(step);
  get(at, &count);
  at += sizeof(count);
  if (version != kStateVersion) {
    Fail("{}: optimizer state format {} (this build reads {})", source, version, kStateVersion);
  }
  if (layout != layout_hash_ || count != n) {
    Fail("{}: optimizer state of another model or trainable layout ({} values, this one has {})",
         source, count, n);
  }
  if (bytes.size() != expected) {
    Fail("{}: optimizer state is {} bytes, expected {} (truncated or corrupt)", source,
         bytes.size(), expected);
  }
  uint64_t stored = 0;
  get(expected - sizeof(stored), &stored);
  if (stored != HashName(bytes.substr(0, expected - sizeof(stored)))) {
    Fail("{}: optimizer state checksum mismatch (corrupt file)", source);
  }
  if (step < 0) Fail("{}: negative optimizer step {}", source, step);
  std::memcpy(m_.data(), bytes.data() + at, sizeof(float) * n);
  std::memcpy(v_.data(), bytes.data() + at + sizeof(float) * n, sizeof(float) * n);
  step_ = step;
}

}  // namespace budvln::model
