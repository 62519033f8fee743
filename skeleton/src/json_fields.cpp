#include "come/skeleton/json_fields.hpp"

#include <stdexcept>

namespace come::json_fields {

void fail(const std::string& name, const std::string& field, const std::string& what) {
    throw std::runtime_error(name + ": " + (field.empty() ? "" : "field " + field + ": ") + what);
}

void checkKeys(const nlohmann::json& object, const std::set<std::string>& allowed,
               const std::string& name, const std::string& prefix) {
    for (const auto& item : object.items())
        if (!allowed.count(item.key())) fail(name, prefix + item.key(), "unknown field");
}

}  // namespace come::json_fields
