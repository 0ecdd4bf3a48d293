// Writes seed corpora: one encoding of each record kind (and of a few shapes
// of rollout, and two of another run) into RECORDS_DIR; with the other
// arguments also a checkpoint of fuzz_model.h's policy into CHECKPOINT_DIR,
// a saved run state (state.json) into RUN_STATE_DIR and a scene pack of a
// small textured scene (scene_fuzz.cc's selector byte 3 first) into
// SCENE_DIR.
//
//   budvln_fuzz_seeds RECORDS_DIR [CHECKPOINT_DIR RUN_STATE_DIR [SCENE_DIR]]
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "env/render/texture_bake.h"
#include "env/sample_scenes.h"
#include "env/scene_pack.h"
#include "fuzz_model.h"
#include "learner/run_state.h"
#include "model/checkpoint.h"
#include "model/policy.h"
#include "sample_records.h"
#include "transport/codec.h"

namespace {

// Seeds of the readers' run (budvln::transport::testing::kTestRun, the
// fuzzer's reader run) and of another one.
template <typename R>
void Write(const std::string& dir, const std::string& name, const R& record,
           const budvln::RunId& run = budvln::transport::testing::kTestRun) {
  std::vector<uint8_t> bytes;
  budvln::transport::Encode(record, run, &bytes);
  FILE* f = std::fopen((dir + "/" + name).c_str(), "wb");
  if (f == nullptr) return;
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 4 && argc != 5) {
    std::fprintf(
        stderr,
        "usage: budvln_fuzz_seeds RECORDS_DIR [CHECKPOINT_DIR RUN_STATE_DIR [SCENE_DIR]]\n");
    return 2;
  }
  namespace t = budvln::transport::testing;
  const std::string dir = argv[1];
  budvln::Rng rng(1);
  Write(dir, "task", t::MakeTask(&rng));
  Write(dir, "rollout_pixels", t::MakeRollout(&rng, budvln::ObsKind::kPixels, 2, 3, 8));
  Write(dir, "rollout_features", t::MakeRollout(&rng, budvln::ObsKind::kFeatures, 1, 4, 0, 16));
  Write(dir, "rollout_rgbd", t::MakeDepthRollout(&rng, /*rgb=*/true, 1, 3, 8));
  Write(dir, "rollout_depth", t::MakeDepthRollout(&rng, /*rgb=*/false, 2, 2, 8));
  Write(dir, "weights", t::MakeWeights(&rng, 64, 3));
  Write(dir, "status", t::MakeStatus(&rng));
  Write(dir, "control", t::MakeControl(&rng));
  Write(dir, "control_other_run", t::MakeControl(&rng), t::kOtherRun);
  Write(dir, "task_other_run", t::MakeTask(&rng), t::kOtherRun);
  if (argc >= 4) {
    namespace fs = std::filesystem;
    const budvln::model::Policy policy(budvln::fuzz::FuzzModel());
    std::ofstream(std::string(argv[2]) + "/policy.ckpt", std::ios::binary)
        << budvln::model::SerializeCheckpoint(policy.params());
    const budvln::model::Policy encoded(budvln::fuzz::FuzzEncoderModel());
    std::ofstream(std::string(argv[2]) + "/policy_encoder.ckpt", std::ios::binary)
        << budvln::model::SerializeCheckpoint(encoded.params());
    // A run state in the middle of fine-tuning, with every kind of member.
    const fs::path tmp = fs::temp_directory_path() / "budvln_fuzz_seed_state";
    budvln::learner::RunStateStore store(tmp);
    budvln::learner::RunState s;
    s.finished = {"pretrain", "eval/pretrained/val_unseen"};
    s.evaluations["eval/pretrained/val_unseen"].episodes = 3;
    s.phase = budvln::learner::PhaseProgress{"finetune", 4, {1, 2, 30}, 0, false};
    s.actor_totals.env_steps = 100;
    s.actor_last[7].rollouts = 2;
    store.Save(&s, "base", "trainer", "optimizer");
    fs::copy_file(tmp / "state.json", fs::path(argv[3]) / "state.json",
                  fs::copy_options::overwrite_existing);
    fs::remove_all(tmp);
  }
  if (argc == 5) {
    // Two rooms with their patterns baked into 8x8 images: every field of
    // a pack, small enough to keep the fuzzer fast.
    const budvln::env::Scene scene =
        budvln::env::BakeTextures(budvln::env::TwoRooms(4.f, 1.f), {1.f, 8});
    std::ofstream(std::string(argv[4]) + "/scenepack", std::ios::binary)
        << '\x03' << budvln::env::EncodeScenePack(scene, 7);
  }
  return 0;
}
