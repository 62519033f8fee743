#include "come/command.hpp"

#include <algorithm>

namespace come::cli {

namespace {
std::vector<Command>& registry() {
    static std::vector<Command> all;  // function-local: safe during static initialisation
    return all;
}
}  // namespace

bool registerCommand(Command command) {
    auto& all = registry();
    auto pos = std::lower_bound(all.begin(), all.end(), command.name,
                                [](const Command& c, const std::string& n) { return c.name < n; });
    all.insert(pos, std::move(command));
    return true;
}

const std::vector<Command>& commands() { return registry(); }

}  // namespace come::cli
