#include "env/habitat_navmesh.h"

#include <DetourNavMesh.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "core/error.h"
#include "env/detour_tile.h"

namespace budvln::env {

namespace {

constexpr size_t kSetHeaderBytes = 40, kSettingsBytes = 56, kTileHeaderBytes = 8;

// Reads little-endian values from the bytes, failing with `file` named.
class Reader {
 public:
  Reader(std::string_view bytes, const std::string& file) : bytes_(bytes), file_(file) {}
  template <typename T>
  T Get(const char* what) {
    if (bytes_.size() - pos_ < sizeof(T)) {
      Fail("{}: ends inside {} ({} bytes)", file_, what, bytes_.size());
    }
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  size_t remaining() const { return bytes_.size() - pos_; }
  const char* here() const { return bytes_.data() + pos_; }

 private:
  std::string_view bytes_;
  const std::string& file_;
  size_t pos_ = 0;
};

template <typename T>
void Put(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

}  // namespace

HabitatNavMesh ParseHabitatNavMesh(std::string_view bytes, const std::string& file) {
  Reader r(bytes, file);
  HabitatNavMesh m;
  if (r.Get<int32_t>("the set header") != kHabitatNavMeshMagic) {
    Fail("{}: not a habitat navmesh (no 'MSET' magic)", file);
  }
  m.version = r.Get<int32_t>("the set header");
  if (m.version != 1 && m.version != 2) {
    Fail("{}: version {}, habitat writes 1 or 2", file, m.version);
  }
  const int32_t tiles = r.Get<int32_t>("the set header");
  if (tiles != 1) Fail("{}: {} tiles; only single-tile navmeshes are read", file, tiles);
  for (int i = 0; i < 7; ++i) r.Get<int32_t>("the navmesh parameters");  // rebuilt from the tile
  if (m.version == 2) {
    NavMeshConfig c;
    float f[13];
    for (float& v : f) v = r.Get<float>("the build settings");
    c.cell_size_m = f[0], c.cell_height_m = f[1], c.agent_height_m = f[2];
    c.agent_radius_m = f[3], c.agent_max_climb_m = f[4], c.agent_max_slope_deg = f[5];
    c.region_min_size = f[6], c.region_merge_size = f[7], c.edge_max_len_m = f[8];
    c.edge_max_error = f[9], c.verts_per_poly = static_cast<int32_t>(f[10]);
    c.detail_sample_dist = f[11], c.detail_sample_max_error = f[12];
    for (int i = 0; i < 4; ++i) r.Get<uint8_t>("the build settings");
    m.settings = c;
  }
  const uint32_t ref = r.Get<uint32_t>("the tile header");
  const int32_t size = r.Get<int32_t>("the tile header");
  if (ref == 0 || size <= 0) Fail("{}: an empty tile", file);
  if (static_cast<size_t>(size) != r.remaining()) {
    Fail("{}: the tile claims {} bytes, the file holds {} after its header", file, size,
         r.remaining());
  }
  m.tile.assign(r.here(), r.here() + size);
  if (const std::string why = ValidateDetourTile(m.tile.data(), m.tile.size()); !why.empty()) {
    Fail("{}: {}", file, why);
  }
  return m;
}

HabitatNavMesh ReadHabitatNavMesh(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail("{}: cannot open the navmesh", path);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return ParseHabitatNavMesh(bytes, path);
}

std::string HabitatNavMeshBytes(const std::vector<uint8_t>& tile, const NavMeshConfig& c) {
  BUDVLN_CHECK(ValidateDetourTile(tile.data(), tile.size()).empty());
  dtMeshHeader h;
  std::memcpy(&h, tile.data(), sizeof(h));
  // What habitat's single-tile build records: the tile's bounds as the
  // mesh's origin and extent, one tile, its polygons; the tile's ref is
  // salt 1 shifted past the polygon bits.
  int poly_bits = 0;
  while ((1 << poly_bits) < h.polyCount) ++poly_bits;
  std::string out;
  Put<int32_t>(&out, kHabitatNavMeshMagic);
  Put<int32_t>(&out, 2);
  Put<int32_t>(&out, 1);
  for (int i = 0; i < 3; ++i) Put<float>(&out, h.bmin[i]);
  Put<float>(&out, h.bmax[0] - h.bmin[0]);
  Put<float>(&out, h.bmax[2] - h.bmin[2]);
  Put<int32_t>(&out, 1);
  Put<int32_t>(&out, h.polyCount);
  for (double v :
       {c.cell_size_m, c.cell_height_m, c.agent_height_m, c.agent_radius_m, c.agent_max_climb_m,
        c.agent_max_slope_deg, c.region_min_size, c.region_merge_size, c.edge_max_len_m,
        c.edge_max_error, static_cast<double>(c.verts_per_poly), c.detail_sample_dist,
        c.detail_sample_max_error}) {
    Put<float>(&out, static_cast<float>(v));
  }
  for (uint8_t flag : {1, 1, 1, 0}) Put<uint8_t>(&out, flag);
  Put<uint32_t>(&out, 1u << poly_bits);
  Put<int32_t>(&out, static_cast<int32_t>(tile.size()));
  out.append(reinterpret_cast<const char*>(tile.data()), tile.size());
  BUDVLN_CHECK(out.size() == kSetHeaderBytes + kSettingsBytes + kTileHeaderBytes + tile.size());
  return out;
}

bool IsHabitatNavMeshFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  int32_t magic = 0;
  in.read(reinterpret_cast<char*>(&magic), sizeof(magic));
  return in.gcount() == sizeof(magic) && magic == kHabitatNavMeshMagic;
}

}  // namespace budvln::env
