// `budvln dataset export-habitat IN OUT`: a generated dataset written the way
// habitat-sim and VLN-CE read theirs, so a habitat user can open budvln's
// benchmark (docs/real-data.md):
//
//   OUT/scene_datasets/<top>/<top>.scene_dataset_config.json
//        stage defaults up [0,0,1], front [0,1,0] (a Matterport-style stage)
//   OUT/scene_datasets/<scene_id>                     the scene as a Z-up .glb:
//        world (x, y, z) written at (x, -z, y), its procedural patterns baked
//        into PNG textures with uvs (texture_bake.h), plain materials as
//        their base colour
//   OUT/scene_datasets/<scene_id stem>.stage_config.json   up, front, render_asset
//   OUT/scene_datasets/<scene_id stem>.navmesh        habitat-sim's .navmesh of
//        the scene (version 2, world frame): the mesh the episodes were made on
//   OUT/datasets/<name>/<split>/<split>.json.gz (+ <split>_gt.json.gz)
//        the episode files, byte for byte
//
// <top> is the first folder of the scene ids ("gen" of
// "gen/house_007/house_007.glb"), so the ids stay as they are: relative to
// OUT/scene_datasets, as VLN-CE's "mp3d/<scan>/<scan>.glb" are relative to
// data/scene_datasets. The semantics sidecar (rooms, objects) is not
// written: habitat does not read it, and without it budvln reads the export
// as any foreign scene, placed by the stage rules and lit by the headlight
// instead of its rooms' ceiling lights.
//
// Nothing is overwritten unless `overwrite`: every target is checked before
// the first file is written (an Error names the first that exists), so the
// export can go into a habitat data folder that already holds other
// datasets. Files are written atomically (a temporary, then rename); the
// episode files last, so an interrupted export has none.
//
// Thread safety: one call per OUT at a time; scenes are exported in
// parallel on `threads` oneTBB workers, and the files do not depend on
// their number. Errors: budvln::Error naming the file, episode or option.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "env/env_config.h"
#include "env/render/texture_bake.h"
#include "env/scene.h"

namespace budvln::env::gen {

struct HabitatExportOptions {
  std::string name;                 // datasets/<name>; default: IN's folder name
  std::string scenes_dir;           // where IN's scene ids resolve; default IN/scenes
  std::vector<std::string> splits;  // default: every split of IN
  BakeOptions bake;
  NavMeshConfig navmesh;  // for a scene without a navmesh cache (built)
  bool overwrite = false;
  int threads = 0;  // oneTBB workers for the scenes; 0: every core; never changes the files
};

struct HabitatExportSummary {
  std::string name;
  std::vector<std::string> splits;
  int64_t episodes = 0;
  std::vector<std::string> scene_ids;  // sorted
  std::vector<std::string> files;      // written, relative to OUT, sorted
};

HabitatExportSummary ExportHabitat(const std::string& in_dir, const std::string& out_dir,
                                   const HabitatExportOptions& options);

// `scene` (world frame) as the Z-up stage the export writes: its patterns
// baked unless it already has images, every position and normal in
// ZUpFrame's file coordinates (scene_frame.h). Loading the written .glb
// under env.scene_frame habitat gives back the baked scene's positions
// exactly (the frame only permutes and negates axes).
Scene HabitatStage(const Scene& scene, const BakeOptions& bake);

}  // namespace budvln::env::gen
