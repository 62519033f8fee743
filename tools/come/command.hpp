#pragma once
// The `come` tool's subcommands. Each lives in tools/come/commands/<name>.cpp and registers
// itself with COME_COMMAND, so adding one touches no other file.
#include <string>
#include <vector>

namespace come::cli {

using CommandFn = int (*)(const std::vector<std::string>& args);

struct Command {
    std::string name;     // "import-bvh", "train", ...
    std::string usage;    // one line: the arguments
    std::string summary;  // one line: what it does
    CommandFn run;
};

bool registerCommand(Command command);
const std::vector<Command>& commands();

}  // namespace come::cli

#define COME_CONCAT_INNER(a, b) a##b
#define COME_CONCAT(a, b) COME_CONCAT_INNER(a, b)
// __COUNTER__, not __LINE__: unity builds put several commands' files in one translation unit.
#define COME_COMMAND(name, usage, summary, fn)                             \
    static const bool COME_CONCAT(come_command_registered_, __COUNTER__) = \
        ::come::cli::registerCommand({name, usage, summary, fn})
