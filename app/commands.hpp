#pragma once
// One registration function per subcommand (app/cmd_<name>.cpp).
#include <CLI/CLI.hpp>

namespace jezero::app {

// Every subcommand's options are owned by its register function; the action
// runs after parsing through the callback it installs.
void register_render(CLI::App& app);
void register_fly(CLI::App& app);
void register_bench(CLI::App& app);
void register_inspect(CLI::App& app);
void register_explain(CLI::App& app);
void register_codegen(CLI::App& app);
void register_train(CLI::App& app);
void register_eval(CLI::App& app);
void register_ensemble(CLI::App& app);
void register_wcet(CLI::App& app);
void register_train_detector(CLI::App& app);
void register_experiment(CLI::App& app);
void register_verify(CLI::App& app);
void register_pipeline(CLI::App& app);
void register_probe(CLI::App& app);

}  // namespace jezero::app
