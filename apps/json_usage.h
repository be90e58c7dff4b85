// `eogs CMD --json-usage`: the arguments of a command as one JSON document
// (schemas/json_usage.schema.json), read from CLI11's option list so that it cannot drift from
// `--help`. Tools that wrap eogs (the QGIS scripts, workflow engines) build forms from it.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace eogs::app {

// The document for one subcommand: {"schema_version", "command", "description", "arguments":
// [{"name", "names", "kind" (positional|option|flag), "type", "default", "required",
// "repeatable", "min_values", "max_values", "help"}]}. --help itself is left out.
std::string JsonUsage(const CLI::App& command);

// For `eogs --json-usage`: {"schema_version", "program", "commands": [<JsonUsage of each>]}.
std::string JsonUsageOfAll(const CLI::App& program);

}  // namespace eogs::app
