#include "json_usage.h"

#include <nlohmann/json.hpp>

namespace eogs::app {
namespace {

constexpr const char* kJsonUsageSchemaVersion = "1.0";

nlohmann::json ArgumentJson(const CLI::Option& option) {
  nlohmann::json names = nlohmann::json::array();
  for (const auto& s : option.get_snames()) names.push_back("-" + s);
  for (const auto& l : option.get_lnames()) names.push_back("--" + l);
  const bool positional = option.get_positional() && names.empty();
  const bool flag = !positional && option.get_items_expected_max() == 0;
  nlohmann::json argument = {
      {"name", positional ? option.get_name(true) : names.back().get<std::string>()},
      {"names", positional ? nlohmann::json::array({option.get_name(true)}) : names},
      {"kind", positional ? "positional" : (flag ? "flag" : "option")},
      {"type", flag ? "BOOLEAN" : option.get_type_name()},
      {"default", nullptr},
      {"required", option.get_required()},
      {"repeatable",
       option.get_multi_option_policy() == CLI::MultiOptionPolicy::TakeAll ||
           option.get_expected_max() > 1 || option.get_items_expected_max() > 1},
      {"min_values", option.get_items_expected_min()},
      {"max_values", nullptr},
      {"help", option.get_description()}};
  if (!option.get_default_str().empty()) argument["default"] = option.get_default_str();
  // CLI11 stores "unbounded" as a large number.
  const int max_values = option.get_items_expected_max();
  if (max_values < (1 << 20)) argument["max_values"] = max_values;
  return argument;
}

nlohmann::json CommandJson(const CLI::App& command) {
  nlohmann::json arguments = nlohmann::json::array();
  for (const CLI::Option* option : command.get_options()) {
    if (option == command.get_help_ptr() || option == command.get_help_all_ptr()) continue;
    arguments.push_back(ArgumentJson(*option));
  }
  return {{"command", command.get_name()},
          {"description", command.get_description()},
          {"arguments", arguments}};
}

}  // namespace

std::string JsonUsage(const CLI::App& command) {
  nlohmann::json document = {{"schema_version", kJsonUsageSchemaVersion}};
  document.update(CommandJson(command));
  return document.dump(2) + "\n";
}

std::string JsonUsageOfAll(const CLI::App& program) {
  nlohmann::json commands = nlohmann::json::array();
  for (const CLI::App* sub : program.get_subcommands([](const CLI::App*) { return true; })) {
    commands.push_back(CommandJson(*sub));
  }
  return nlohmann::json({{"schema_version", kJsonUsageSchemaVersion},
                         {"program", "eogs"},
                         {"commands", commands}})
             .dump(2) +
         "\n";
}

}  // namespace eogs::app
