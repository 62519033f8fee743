#include "tensor/safetensors_torch.hpp"

#include <cstring>
#include <stdexcept>

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "safetensors data is little-endian; this code copies it as native memory"
#endif

namespace come {

io::DType toDType(torch::ScalarType type) {
    switch (type) {
        case torch::kFloat64:
            return io::DType::F64;
        case torch::kFloat32:
            return io::DType::F32;
        case torch::kFloat16:
            return io::DType::F16;
        case torch::kBFloat16:
            return io::DType::BF16;
        case torch::kInt64:
            return io::DType::I64;
        case torch::kInt32:
            return io::DType::I32;
        case torch::kInt16:
            return io::DType::I16;
        case torch::kInt8:
            return io::DType::I8;
        case torch::kUInt8:
            return io::DType::U8;
        case torch::kBool:
            return io::DType::Bool;
        default:
            throw std::runtime_error(std::string("safetensors: cannot store tensors of type ") +
                                     c10::toString(type));
    }
}

torch::ScalarType toScalarType(io::DType dtype) {
    switch (dtype) {
        case io::DType::F64:
            return torch::kFloat64;
        case io::DType::F32:
            return torch::kFloat32;
        case io::DType::F16:
            return torch::kFloat16;
        case io::DType::BF16:
            return torch::kBFloat16;
        case io::DType::I64:
            return torch::kInt64;
        case io::DType::I32:
            return torch::kInt32;
        case io::DType::I16:
            return torch::kInt16;
        case io::DType::I8:
            return torch::kInt8;
        case io::DType::U8:
            return torch::kUInt8;
        case io::DType::Bool:
            return torch::kBool;
    }
    throw std::logic_error("safetensors: unknown DType");
}

torch::Tensor toTensor(const io::TensorView& view, bool widenToFloat32) {
    auto tensor = torch::empty(view.shape, torch::TensorOptions().dtype(toScalarType(view.dtype)));
    // Sizes were checked by the parser: numel * element size == view.bytes.
    if (view.bytes) std::memcpy(tensor.data_ptr(), view.data, view.bytes);
    if (widenToFloat32 && (view.dtype == io::DType::F16 || view.dtype == io::DType::BF16))
        tensor = tensor.to(torch::kFloat32);
    return tensor;
}

LoadedTensors loadTensorsWithMetadata(const std::filesystem::path& path, bool widenToFloat32) {
    const auto file = io::SafetensorsFile::open(path);
    LoadedTensors out;
    for (const auto& view : file.tensors())
        out.tensors.emplace(view.name, toTensor(view, widenToFloat32));
    out.metadata = file.metadata();
    return out;
}

std::map<std::string, torch::Tensor> loadTensors(const std::filesystem::path& path,
                                                 bool widenToFloat32) {
    return loadTensorsWithMetadata(path, widenToFloat32).tensors;
}

void saveTensors(const std::filesystem::path& path, const NamedTensors& tensors,
                 const std::map<std::string, std::string>& metadata, bool storeHalf) {
    std::vector<torch::Tensor> keepAlive;
    std::vector<io::TensorToWrite> toWrite;
    keepAlive.reserve(tensors.size());
    toWrite.reserve(tensors.size());
    for (const auto& [name, tensor] : tensors) {
        if (!tensor.defined())
            throw std::runtime_error(path.string() + ": tensor '" + name + "' is undefined");
        auto cpu = tensor.detach().to(torch::kCPU).contiguous();
        if (storeHalf &&
            (cpu.scalar_type() == torch::kFloat32 || cpu.scalar_type() == torch::kFloat64))
            cpu = cpu.to(torch::kFloat16);
        io::TensorToWrite entry;
        entry.name = name;
        try {
            entry.dtype = toDType(cpu.scalar_type());
        } catch (const std::runtime_error& e) {
            throw std::runtime_error(path.string() + ": tensor '" + name + "': " + e.what());
        }
        entry.shape = cpu.sizes().vec();
        entry.bytes = std::string_view(static_cast<const char*>(cpu.data_ptr()),
                                       size_t(cpu.numel()) * cpu.element_size());
        keepAlive.push_back(std::move(cpu));
        toWrite.push_back(std::move(entry));
    }
    io::writeSafetensors(path, toWrite, metadata);
}

}  // namespace come
