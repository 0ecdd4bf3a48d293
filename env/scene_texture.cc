#include "env/scene_texture.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "core/error.h"

namespace budvln::env {

namespace {

constexpr double kMaxChannel = 255.0;
constexpr int kGlClampToEdge = 33071;
constexpr int kGlMirroredRepeat = 33648;
constexpr int kGlRepeat = 10497;

uint8_t ToByte(double srgb01) {
  return static_cast<uint8_t>(std::lround(std::clamp(srgb01, 0.0, 1.0) * kMaxChannel));
}

// The level below `up`: each texel the linear-light mean of the (up to) 2x2
// texels above it; an odd last row or column is folded into its neighbour's.
MipLevel Halve(const MipLevel& up, const std::array<double, 256>& to_linear) {
  MipLevel down;
  down.width = std::max(1, up.width / 2);
  down.height = std::max(1, up.height / 2);
  down.rgb.resize(static_cast<size_t>(down.width) * down.height * 3);
  for (int y = 0; y < down.height; ++y) {
    const int y0 = std::min(2 * y, up.height - 1);
    const int y1 = y == down.height - 1 ? up.height - 1 : std::min(2 * y + 1, up.height - 1);
    for (int x = 0; x < down.width; ++x) {
      const int x0 = std::min(2 * x, up.width - 1);
      const int x1 = x == down.width - 1 ? up.width - 1 : std::min(2 * x + 1, up.width - 1);
      for (int c = 0; c < 3; ++c) {
        double sum = 0;
        int n = 0;
        for (int yy = y0; yy <= y1; ++yy) {
          for (int xx = x0; xx <= x1; ++xx) {
            sum += to_linear[up.rgb[(static_cast<size_t>(yy) * up.width + xx) * 3 + c]];
            ++n;
          }
        }
        down.rgb[(static_cast<size_t>(y) * down.width + x) * 3 + c] = ToByte(LinearToSrgb(sum / n));
      }
    }
  }
  return down;
}

}  // namespace

double SrgbToLinear(double s) {
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}

double LinearToSrgb(double l) {
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? l * 12.92 : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
}

MipLevel DecodeImage(std::span<const uint8_t> bytes, const std::string& what) {
  if (bytes.empty()) Fail("{}: the image is empty", what);
  cv::Mat decoded;
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1,
                      const_cast<uint8_t*>(bytes.data()));  // read only
    // glTF uvs address the pixels as stored: no EXIF rotation.
    decoded = cv::imdecode(raw, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
  } catch (const cv::Exception& e) {
    Fail("{}: cannot decode the image: {}", what, e.what());
  }
  if (decoded.empty() || decoded.depth() != CV_8U) {
    Fail("{}: not a PNG or JPEG image OpenCV can decode", what);
  }
  cv::Mat rgb;
  try {
    cv::cvtColor(decoded, rgb, cv::COLOR_BGR2RGB);
  } catch (const cv::Exception& e) {
    Fail("{}: cannot convert the image to RGB: {}", what, e.what());
  }
  MipLevel level;
  level.width = rgb.cols;
  level.height = rgb.rows;
  level.rgb.resize(static_cast<size_t>(rgb.cols) * rgb.rows * 3);
  for (int y = 0; y < rgb.rows; ++y) {
    std::copy_n(rgb.ptr<uint8_t>(y), static_cast<size_t>(rgb.cols) * 3,
                level.rgb.data() + static_cast<size_t>(y) * rgb.cols * 3);
  }
  return level;
}

std::vector<uint8_t> EncodePng(const MipLevel& level, const std::string& what) {
  cv::Mat rgb(level.height, level.width, CV_8UC3, const_cast<uint8_t*>(level.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uint8_t> png;
  try {
    if (!cv::imencode(".png", bgr, png)) Fail("{}: OpenCV cannot encode the image as PNG", what);
  } catch (const cv::Exception& e) {
    Fail("{}: cannot encode the image as PNG: {}", what, e.what());
  }
  return png;
}

TextureImage MakeTexture(MipLevel level0, const std::array<double, 3>& factor, Wrap wrap_u,
                         Wrap wrap_v, std::string name) {
  BUDVLN_CHECK(level0.width > 0 && level0.height > 0 &&
               level0.rgb.size() == static_cast<size_t>(level0.width) * level0.height * 3);
  std::array<double, 256> to_linear{};
  for (int i = 0; i < 256; ++i) to_linear[i] = SrgbToLinear(i / kMaxChannel);
  if (factor != std::array<double, 3>{1, 1, 1}) {
    // One table per channel: 256 values instead of a pow per texel.
    std::array<std::array<uint8_t, 256>, 3> baked{};
    for (int c = 0; c < 3; ++c) {
      for (int i = 0; i < 256; ++i) baked[c][i] = ToByte(LinearToSrgb(to_linear[i] * factor[c]));
    }
    for (size_t i = 0; i < level0.rgb.size(); ++i) level0.rgb[i] = baked[i % 3][level0.rgb[i]];
  }
  TextureImage image;
  image.name = std::move(name);
  image.wrap_u = wrap_u;
  image.wrap_v = wrap_v;
  image.levels.push_back(std::move(level0));
  while (image.levels.back().width > 1 || image.levels.back().height > 1) {
    image.levels.push_back(Halve(image.levels.back(), to_linear));
  }
  return image;
}

void CheckSurfaces(const Scene& s, const std::string& what) {
  const size_t nv = s.vertices.size();
  for (const auto& [n, field] :
       {std::pair{s.normals.size(), "normals"}, std::pair{s.uvs.size(), "uvs"},
        std::pair{s.colors.size(), "colours"}}) {
    if (n != 0 && n != nv) Fail("{}: {} {} for {} vertices", what, n, field, nv);
  }
  for (const auto& uv : s.uvs) {
    if (!std::isfinite(uv[0]) || !std::isfinite(uv[1])) Fail("{}: a uv is not finite", what);
  }
  for (size_t i = 0; i < s.images.size(); ++i) {
    const TextureImage& image = s.images[i];
    if (image.levels.empty()) Fail("{}: image {} ('{}') has no pixels", what, i, image.name);
    for (size_t k = 0; k < image.levels.size(); ++k) {
      const MipLevel& l = image.levels[k];
      if (l.width <= 0 || l.height <= 0 ||
          l.rgb.size() != static_cast<size_t>(l.width) * static_cast<size_t>(l.height) * 3) {
        Fail("{}: image {} ('{}') level {} is {}x{} with {} bytes", what, i, image.name, k, l.width,
             l.height, l.rgb.size());
      }
      // The halving chain down to 1x1 that GL's mipmapping needs.
      if (k > 0) {
        const MipLevel& up = image.levels[k - 1];
        if (l.width != std::max(1, up.width / 2) || l.height != std::max(1, up.height / 2)) {
          Fail("{}: image {} ('{}') level {} is {}x{} below a {}x{} level", what, i, image.name, k,
               l.width, l.height, up.width, up.height);
        }
      }
    }
    if (image.levels.back().width != 1 || image.levels.back().height != 1) {
      Fail("{}: image {} ('{}') has no 1x1 level", what, i, image.name);
    }
  }
  for (const Material& m : s.materials) {
    if (m.image < -1 || m.image >= static_cast<int32_t>(s.images.size())) {
      Fail("{}: material '{}' names image {} of {}", what, m.name, m.image, s.images.size());
    }
    if (m.image >= 0 && s.uvs.empty()) {
      Fail("{}: material '{}' has an image but no vertex has texture coordinates", what, m.name);
    }
  }
}

Wrap WrapOfGl(int gl_wrap) {
  if (gl_wrap == kGlClampToEdge) return Wrap::kClamp;
  if (gl_wrap == kGlMirroredRepeat) return Wrap::kMirror;
  return Wrap::kRepeat;
}

int GlOfWrap(Wrap wrap) {
  switch (wrap) {
    case Wrap::kClamp:
      return kGlClampToEdge;
    case Wrap::kMirror:
      return kGlMirroredRepeat;
    case Wrap::kRepeat:
      break;
  }
  return kGlRepeat;
}

}  // namespace budvln::env
