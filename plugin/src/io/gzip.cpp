#include "io/gzip.hpp"

#include <zlib.h>

#include <limits>
#include <stdexcept>

namespace come::io {

std::string gunzip(std::string_view compressed, const std::string& name, size_t maxBytes) {
    if (compressed.size() > std::numeric_limits<uInt>::max())
        throw std::runtime_error(name + ": compressed stream too large");
    z_stream stream{};
    // 32 + MAX_WBITS: accept a gzip or zlib header.
    if (inflateInit2(&stream, 32 + MAX_WBITS) != Z_OK)
        throw std::runtime_error(name + ": cannot initialise zlib");
    stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
    stream.avail_in = uInt(compressed.size());
    std::string out;
    char buffer[1 << 16];
    int status = Z_OK;
    while (status != Z_STREAM_END) {
        stream.next_out = reinterpret_cast<Bytef*>(buffer);
        stream.avail_out = sizeof(buffer);
        status = inflate(&stream, Z_NO_FLUSH);
        if (status != Z_OK && status != Z_STREAM_END) {
            const std::string why = status == Z_BUF_ERROR ? "truncated stream"
                                    : stream.msg          ? stream.msg
                                                          : "corrupt stream";
            inflateEnd(&stream);
            throw std::runtime_error(name + ": cannot decompress (" + why + ")");
        }
        const size_t produced = sizeof(buffer) - stream.avail_out;
        if (out.size() + produced > maxBytes) {
            inflateEnd(&stream);
            throw std::runtime_error(name + ": decompresses to more than " +
                                     std::to_string(maxBytes) + " bytes");
        }
        out.append(buffer, produced);
    }
    const bool trailing = stream.avail_in != 0;
    inflateEnd(&stream);
    if (trailing) throw std::runtime_error(name + ": unexpected bytes after the compressed stream");
    return out;
}

}  // namespace come::io
