#include "actors/actor_config.h"
#include "actors/probe_monitor.h"
#include "apps/cli.h"
#include "core/run_dir.h"
#include "env/env_config.h"
#include "env/render/render_config.h"
#include "gen/gen_config.h"
#include "learner/learner_config.h"
#include "learner/session.h"
#include "model/model_config.h"
#include "transport/transport.h"

namespace budvln::apps {

const config::Schema& FullSchema() {
  static const config::Schema* schema = [] {
    auto* s = new config::Schema;
    RunConfigSection().Declare(s);
    transport::TransportConfigSection().Declare(s);
    transport::SecurityConfigSection().Declare(s);
    model::ModelConfigSection().Declare(s);
    env::EnvConfigSection().Declare(s);
    env::NavMeshConfigSection().Declare(s);
    env::RenderConfigSection().Declare(s);
    env::gen::DeclareGenSections(s);
    actors::ActorConfigSection().Declare(s);
    actors::TriggerConfigSection().Declare(s);
    learner::LearnerConfigSection().Declare(s);
    learner::PretrainConfigSection().Declare(s);
    learner::DataConfigSection().Declare(s);
    return s;
  }();
  return *schema;
}

}  // namespace budvln::apps
