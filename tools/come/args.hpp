#pragma once
// A small, strict option parser for the subcommands: `--name value`, `--flag`, positionals.
// Unknown options, missing values and malformed numbers are errors that name the option.
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace come::cli {

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class Args {
public:
    // `valued`: options that take a value; `flags`: options that take none.
    Args(const std::vector<std::string>& argv, const std::set<std::string>& valued,
         const std::set<std::string>& flags = {});

    bool has(const std::string& name) const;
    std::string str(const std::string& name) const;  // required
    std::string str(const std::string& name, const std::string& fallback) const;
    std::optional<std::string> optional(const std::string& name) const;
    int64_t integer(const std::string& name, int64_t fallback) const;
    int64_t integer(const std::string& name) const;
    double number(const std::string& name, double fallback) const;
    double number(const std::string& name) const;
    const std::vector<std::string>& positional() const { return positional_; }

private:
    std::map<std::string, std::string> values_;
    std::set<std::string> flags_;
    std::vector<std::string> positional_;
};

}  // namespace come::cli
