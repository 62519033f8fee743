// `come`: one tool for import, training, evaluation, generation, export and benchmarks.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "come/args.hpp"
#include "come/command.hpp"

namespace {

void printUsage() {
    std::printf("usage: come <command> [options]\n\ncommands:\n");
    for (const auto& c : come::cli::commands())
        std::printf("  %-16s %s\n", c.name.c_str(), c.summary.c_str());
    std::printf("\n`come <command> --help` shows a command's options.\n");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "help") {
        printUsage();
        return argc < 2 ? 2 : 0;
    }
    const std::string name = argv[1];
    for (const auto& c : come::cli::commands()) {
        if (c.name != name) continue;
        std::vector<std::string> args(argv + 2, argv + argc);
        if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
            std::printf("usage: come %s %s\n%s\n", c.name.c_str(), c.usage.c_str(), c.summary.c_str());
            return 0;
        }
        try {
            return c.run(args);
        } catch (const come::cli::UsageError& e) {
            std::fprintf(stderr, "come %s: %s\nusage: come %s %s\n", name.c_str(), e.what(),
                         c.name.c_str(), c.usage.c_str());
            return 2;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "come %s: error: %s\n", name.c_str(), e.what());
            return 1;
        }
    }
    std::fprintf(stderr, "come: unknown command '%s'\n", name.c_str());
    printUsage();
    return 2;
}
