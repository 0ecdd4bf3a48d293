// `budvln transport probe`: lists the participants and topics on a DDS
// domain (for debugging a cluster: who is there, who writes and reads what).
#include <chrono>
#include <cstdio>

#include "apps/cli.h"
#include "transport/probe.h"
#include "transport/transport.h"

namespace budvln::apps {

void RegisterTransportCommand(CLI::App* app) {
  auto* cmd = app->add_subcommand("transport", "Inspect the DDS transport");
  cmd->require_subcommand(1);

  // CLI11 keeps references to option storage: give it static lifetime.
  static ConfigArgs args_storage;
  static int listen_ms_storage = 2000;
  ConfigArgs* args = &args_storage;
  int* listen_ms = &listen_ms_storage;
  auto* probe = cmd->add_subcommand(
      "probe", "List the participants and topics on transport.domain_id (joins it silently)");
  AddConfigOptions(probe, args);
  probe->add_option("--listen-ms", *listen_ms, "How long to listen for discovery (ms)")
      ->check(CLI::Range(1, 600000));
  probe->callback([args, listen_ms] {
    const config::Config config = LoadConfig(*args);
    const transport::TransportConfig t = transport::TransportConfigFor(config, "actor");
    const transport::ProbeResult r =
        transport::ProbeDomain(t, std::chrono::milliseconds(*listen_ms));
    std::fputs(transport::FormatProbe(r, t.domain_id).c_str(), stdout);
  });
}

}  // namespace budvln::apps
