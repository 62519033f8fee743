#include "come/args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace come::cli {

Args::Args(const std::vector<std::string>& argv, const std::set<std::string>& valued,
           const std::set<std::string>& flags) {
    for (size_t i = 0; i < argv.size(); ++i) {
        const std::string& a = argv[i];
        if (a.rfind("--", 0) != 0 || a.size() == 2) {
            positional_.push_back(a);
            continue;
        }
        std::string name = a.substr(2);
        std::string value;
        bool inlineValue = false;
        if (auto eq = name.find('='); eq != std::string::npos) {
            value = name.substr(eq + 1);
            name = name.substr(0, eq);
            inlineValue = true;
        }
        if (flags.count(name)) {
            if (inlineValue) throw UsageError("option --" + name + " takes no value");
            flags_.insert(name);
        } else if (valued.count(name)) {
            if (!inlineValue) {
                if (i + 1 >= argv.size()) throw UsageError("option --" + name + " needs a value");
                value = argv[++i];
            }
            if (values_.count(name)) throw UsageError("option --" + name + " given twice");
            values_[name] = value;
        } else {
            throw UsageError("unknown option --" + name);
        }
    }
}

bool Args::has(const std::string& name) const {
    return flags_.count(name) > 0 || values_.count(name) > 0;
}

std::string Args::str(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) throw UsageError("missing required option --" + name);
    return it->second;
}

std::string Args::str(const std::string& name, const std::string& fallback) const {
    auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
}

std::optional<std::string> Args::optional(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) return std::nullopt;
    return it->second;
}

int64_t Args::integer(const std::string& name) const {
    const std::string text = str(name);
    errno = 0;
    char* end = nullptr;
    long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno == ERANGE)
        throw UsageError("option --" + name + ": '" + text + "' is not an integer");
    return v;
}

int64_t Args::integer(const std::string& name, int64_t fallback) const {
    return values_.count(name) ? integer(name) : fallback;
}

double Args::number(const std::string& name) const {
    const std::string text = str(name);
    errno = 0;
    char* end = nullptr;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
        throw UsageError("option --" + name + ": '" + text + "' is not a finite number");
    return v;
}

double Args::number(const std::string& name, double fallback) const {
    return values_.count(name) ? number(name) : fallback;
}

}  // namespace come::cli
