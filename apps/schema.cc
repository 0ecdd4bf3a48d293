#include "apps/cli.h"
#include "core/run_dir.h"
#include "model/model_config.h"

namespace budvln::apps {

const config::Schema& FullSchema() {
  static const config::Schema* schema = [] {
    auto* s = new config::Schema;
    RunConfigSection().Declare(s);
    model::ModelConfigSection().Declare(s);
    return s;
  }();
  return *schema;
}

}  // namespace budvln::apps
