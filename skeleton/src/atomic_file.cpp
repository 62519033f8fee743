#include "come/skeleton/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

namespace come {

namespace {

std::filesystem::path temporaryNameFor(const std::filesystem::path& path) {
    static std::atomic<unsigned> counter{0};
    std::random_device rd;
    std::ostringstream name;
    name << "." << path.filename().string() << ".tmp-" << ::getpid() << "-" << counter++ << "-"
         << std::hex << rd();
    return path.parent_path() / name.str();
}

void syncFile(const std::filesystem::path& path) {
    int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) return;
    ::fsync(fd);
    ::close(fd);
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write) {
    const auto dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    const auto tmp = temporaryNameFor(dir / path.filename());
    try {
        {
            std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
            if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
            write(out);
            out.flush();
            if (!out) throw std::runtime_error(path.string() + ": write failed (disk full?)");
        }
        syncFile(tmp);
        std::filesystem::rename(tmp, path);
    } catch (...) {
        std::filesystem::remove(tmp, ec);
        throw;
    }
}

void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
    writeFileAtomically(path, [&](std::ostream& out) {
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    });
}

void replaceDirectoryAtomically(const std::filesystem::path& dir,
                                const std::function<void(const std::filesystem::path&)>& fill) {
    const auto parent = dir.parent_path().empty() ? std::filesystem::path(".") : dir.parent_path();
    std::filesystem::create_directories(parent);
    const auto tmp = temporaryNameFor(parent / dir.filename());
    std::error_code ec;
    try {
        std::filesystem::create_directories(tmp);
        fill(tmp);
        // The previous folder is moved aside, not removed, until the new one is in its place.
        const auto old = temporaryNameFor(parent / (dir.filename().string() + ".old"));
        const bool hadPrevious = std::filesystem::exists(dir);
        if (hadPrevious) std::filesystem::rename(dir, old);
        try {
            std::filesystem::rename(tmp, dir);
        } catch (...) {
            if (hadPrevious) std::filesystem::rename(old, dir, ec);
            throw;
        }
        std::filesystem::remove_all(old, ec);
    } catch (...) {
        std::filesystem::remove_all(tmp, ec);
        throw;
    }
}

std::string readFileLimited(const std::filesystem::path& path, size_t maxBytes) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw std::runtime_error(path.string() + ": not a readable file");
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw std::runtime_error(path.string() + ": cannot read its size");
    if (size > maxBytes)
        throw std::runtime_error(path.string() + ": " + std::to_string(size) +
                                 " bytes is larger than the limit of " + std::to_string(maxBytes));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path.string() + ": cannot open");
    std::string bytes(size, '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    if (static_cast<size_t>(in.gcount()) != size)
        throw std::runtime_error(path.string() + ": short read");
    return bytes;
}

}  // namespace come
