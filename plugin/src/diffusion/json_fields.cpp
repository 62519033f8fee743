#include "diffusion/json_fields.hpp"

#include <cmath>

namespace come::diffusion::jsonf {

void fail(const std::string& path, const std::string& message) {
    throw FormatError(path + ": " + message);
}

namespace {
std::string kindOf(const nlohmann::json& v) {
    return v.type_name();
}
}  // namespace

const nlohmann::json& field(const nlohmann::json& object, const std::string& key,
                            const std::string& path) {
    if (!object.is_object()) fail(path, "expected an object, got " + kindOf(object));
    const auto it = object.find(key);
    if (it == object.end()) fail(path + "." + key, "missing");
    return *it;
}

const nlohmann::json* optionalField(const nlohmann::json& object, const std::string& key,
                                    const std::string& path) {
    if (!object.is_object()) fail(path, "expected an object, got " + kindOf(object));
    const auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
}

const nlohmann::json& element(const nlohmann::json& array, size_t index, const std::string& path) {
    if (!array.is_array() || index >= array.size())
        fail(path + "[" + std::to_string(index) + "]", "missing");
    return array[index];
}

const nlohmann::json& array(const nlohmann::json& value, const std::string& path, size_t maxSize) {
    if (!value.is_array()) fail(path, "expected an array, got " + kindOf(value));
    if (value.size() > maxSize)
        fail(path, "has " + std::to_string(value.size()) + " entries, at most " +
                       std::to_string(maxSize) + " allowed");
    return value;
}

double number(const nlohmann::json& value, const std::string& path) {
    if (!value.is_number()) fail(path, "expected a number, got " + kindOf(value));
    const double v = value.get<double>();
    if (!std::isfinite(v)) fail(path, "not finite");
    return v;
}

int64_t integer(const nlohmann::json& value, const std::string& path, int64_t min, int64_t max) {
    if (!value.is_number()) fail(path, "expected an integer, got " + kindOf(value));
    int64_t v = 0;
    if (value.is_number_integer()) {
        if (value.is_number_unsigned() && value.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX))
            fail(path, "integer too large");
        v = value.get<int64_t>();
    } else {
        const double d = value.get<double>();
        if (!std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9.0e15)
            fail(path, "expected an integer, got " + value.dump());
        v = static_cast<int64_t>(d);
    }
    if (v < min || v > max)
        fail(path, std::to_string(v) + " outside [" + std::to_string(min) + ", " +
                       std::to_string(max) + "]");
    return v;
}

bool boolean(const nlohmann::json& value, const std::string& path) {
    if (!value.is_boolean()) fail(path, "expected true or false, got " + kindOf(value));
    return value.get<bool>();
}

std::string string(const nlohmann::json& value, const std::string& path) {
    if (!value.is_string()) fail(path, "expected a string, got " + kindOf(value));
    return value.get<std::string>();
}

std::vector<double> numbers(const nlohmann::json& value, const std::string& path, size_t maxSize) {
    array(value, path, maxSize);
    std::vector<double> out;
    out.reserve(value.size());
    for (size_t i = 0; i < value.size(); ++i)
        out.push_back(number(value[i], path + "[" + std::to_string(i) + "]"));
    return out;
}

namespace {
void fill(const nlohmann::json& value, at::IntArrayRef shape, size_t dim, const std::string& path,
          std::vector<double>& out) {
    if (dim == shape.size()) {
        out.push_back(number(value, path));
        return;
    }
    if (!value.is_array() || static_cast<int64_t>(value.size()) != shape[dim])
        fail(path,
             "expected a list of " + std::to_string(shape[dim]) + " (shape " + c10::str(shape) +
                 "), got " +
                 (value.is_array() ? std::to_string(value.size()) + " entries" : kindOf(value)));
    for (size_t i = 0; i < value.size(); ++i)
        fill(value[i], shape, dim + 1, path + "[" + std::to_string(i) + "]", out);
}
}  // namespace

torch::Tensor tensor(const nlohmann::json& value, at::IntArrayRef shape, const std::string& path) {
    std::vector<double> flat;
    fill(value, shape, 0, path, flat);
    return torch::tensor(flat, torch::kFloat64).reshape(shape).clone();
}

}  // namespace come::diffusion::jsonf
