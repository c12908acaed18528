// jezero: one tool, a subcommand per job (docs/architecture.md).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>

#include "app/commands.hpp"
#include "common/input_error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Jezero: vision-based Mars landing GNC with adversarial-attack detection"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "jezero 0.1.0");
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "debug logging");
  app.parse_complete_callback([&] {
    if (verbose) spdlog::set_level(spdlog::level::debug);
  });
  jezero::app::register_render(app);
  jezero::app::register_fly(app);
  jezero::app::register_bench(app);
  jezero::app::register_inspect(app);
  jezero::app::register_explain(app);
  jezero::app::register_codegen(app);
  jezero::app::register_train(app);
  jezero::app::register_eval(app);
  jezero::app::register_ensemble(app);
  jezero::app::register_wcet(app);
  jezero::app::register_train_detector(app);
  jezero::app::register_experiment(app);
  jezero::app::register_verify(app);
  jezero::app::register_pipeline(app);
  jezero::app::register_probe(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const jezero::InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
