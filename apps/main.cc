// eogs: satellite images with RPC cameras -> DSM, mesh and accuracy report (EOGS++).
// The dispatcher: builds one CLI11 subcommand per Command, maps exceptions to exit codes
// (0 ok, 1 runtime failure, 2 usage or bad input) and prints one error line, never a trace.

#include "command.h"
#include "json_usage.h"

#include "io/gdal_config.h"
#include "util/error.h"
#include "util/parallel.h"
#include "util/version.h"

#include <CLI/CLI.hpp>
#include <gdal.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <malloc.h>
#include <string>
#include <vector>

namespace {

// The arguments with GDAL's single-dash long options (-of, -co), which CLI11 cannot declare,
// spelled --of and --co; everything after a "--" stays as it is.
std::vector<std::string> GdalStyleArguments(int argc, char** argv) {
  std::vector<std::string> arguments;
  bool literal = false;
  for (int i = 1; i < argc; ++i) {
    std::string argument = argv[i];
    if (argument == "--") literal = true;
    if (!literal && (argument == "-of" || argument == "-co")) argument = "-" + argument;
    arguments.push_back(argument);
  }
  return arguments;
}

// The subcommand named in `arguments` (the first argument that is one), or nullptr.
CLI::App* NamedSubcommand(CLI::App& app, const std::vector<std::string>& arguments) {
  for (const std::string& argument : arguments) {
    if (argument == "--") break;
    for (CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      if (sub->get_name() == argument) return sub;
    }
  }
  return nullptr;
}

int Main(int argc, char** argv) {
  using namespace eogs;
  CLI::App app{
      "eogs: multi-view WorldView-3 images with RPC cameras -> DSM (GeoTIFF, UTM), mesh "
      "and accuracy report, by EOGS++ Gaussian splatting."};
  app.name("eogs");
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("eogs ") + kVersion + " (" + kGitSha + ")");
  app.footer("Run 'eogs COMMAND --help' for the options of one command.");

  app::GlobalOptions global;
  // --config KEY VALUE, repeatable, before or after the command name (as in GDAL's utilities).
  std::vector<std::string> config;
  auto add_config = [&config](CLI::App& target) {
    target
        .add_option("--config",
                    config,
                    "Set a GDAL configuration option, e.g. --config GDAL_CACHEMAX 512 "
                    "(repeatable)")
        ->type_name("KEY VALUE")
        ->expected(2)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  };
  add_config(app);
  app.add_flag("--json-usage")->description("Print every command's arguments as JSON");
  auto commands = app::MakeCommands();
  app::Command* selected = nullptr;
  for (auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command->Name(), command->Description());
    sub->add_flag("-q,--quiet", global.quiet, "Quiet: no progress or information on stderr");
    sub->add_flag("--progress",
                  global.progress,
                  "Print GDAL-style progress (0...10...100 - done.) on stderr");
    sub->add_flag("--json-usage")->description("Print this command's arguments as JSON and exit");
    command->AddArgs(*sub);
    // train, synth and bench declare --threads themselves (it is part of their results).
    if (sub->get_option_no_throw("--threads") == nullptr) {
      sub->add_option("--threads", global.threads, "Worker threads (0 = all cores)")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
    }
    add_config(*sub);
    sub->final_callback([&selected, c = command.get()] { selected = c; });
  }

  std::vector<std::string> arguments = GdalStyleArguments(argc, argv);
  CLI::App* named = NamedSubcommand(app, arguments);
  const auto literal_end = std::find(arguments.begin(), arguments.end(), std::string("--"));
  if (std::find(arguments.begin(), literal_end, std::string("--json-usage")) != literal_end) {
    // Answered before parsing, so that the command's required arguments are not needed.
    std::fputs(named != nullptr ? app::JsonUsage(*named).c_str() : app::JsonUsageOfAll(app).c_str(),
               stdout);
    return 0;
  }
  const std::string usage_hint = named != nullptr
                                     ? "Run 'eogs " + named->get_name() + " --help' for usage."
                                     : "Run 'eogs --help' or 'eogs COMMAND --help' for usage.";

  try {
    std::reverse(arguments.begin(), arguments.end());  // CLI11 takes them last-first
    app.parse(arguments);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ERROR: %s\n%s\n", e.what(), usage_hint.c_str());
    return 2;
  }
  if (selected == nullptr) return 2;
  if (global.quiet) global.progress = false;

  try {
    // Set before the drivers register, as GDAL's utilities do (GDAL_SKIP, GDAL_DATA...).
    for (std::size_t i = 0; i + 1 < config.size(); i += 2) {
      io::SetGdalConfigOption(config[i], config[i + 1]);
    }
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 2;
  }
  GDALAllRegister();
  try {
    const util::ThreadLimit limit(global.threads);
    return selected->Run(global);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Keep freed memory in the heap: training allocates and frees renders, gradient images and
  // per-Gaussian buffers of many MB every iteration, and glibc would otherwise return them to the
  // OS, so each iteration paid page faults on first touch (measured: SSIM on 800 × 800 × 3 went
  // from 1.26 s to 0.26 s per forward+backward on this machine).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  try {
    return Main(argc, argv);
  } catch (...) {
    std::fputs("ERROR: unexpected failure\n", stderr);
    return 1;
  }
}
