#include "come/skeleton/image.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"

// stb's single-header libraries, compiled here only and kept file-local (static) so that they
// never clash with another copy of stb linked into the same program.
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_easy_font.h>
#include <stb/stb_image_write.h>

namespace come {

namespace {

// The text stb_easy_font accepts: printable ASCII and newlines, at most 4096 bytes per call.
std::string sanitizeText(std::string_view text) {
    std::string out;
    out.reserve(std::min<size_t>(text.size(), 4096));
    for (char c : text.substr(0, 4096)) {
        const auto u = static_cast<unsigned char>(c);
        out.push_back((u == '\n' || (u >= 32 && u < 127)) ? c : '?');
    }
    return out;
}

}  // namespace

Image::Image(int width, int height, Rgb background) : width_(width), height_(height) {
    if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide)
        throw std::invalid_argument("image size " + std::to_string(width) + "x" +
                                    std::to_string(height) + " outside 1.." +
                                    std::to_string(kMaxSide));
    pixels_.resize(static_cast<size_t>(width) * static_cast<size_t>(height) * 3);
    fill(background);
}

Rgb Image::pixel(int x, int y) const {
    if (x < 0 || y < 0 || x >= width_ || y >= height_)
        throw std::out_of_range("pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                                ") outside the image");
    const uint8_t* p = &pixels_[(static_cast<size_t>(y) * width_ + x) * 3];
    return {p[0], p[1], p[2]};
}

void Image::fill(Rgb color) {
    for (size_t i = 0; i < pixels_.size(); i += 3) {
        pixels_[i] = color.r;
        pixels_[i + 1] = color.g;
        pixels_[i + 2] = color.b;
    }
}

void Image::setPixel(int x, int y, Rgb color) {
    blendPixel(x, y, color, 1.0f);
}

void Image::blendPixel(int x, int y, Rgb color, float alpha) {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    if (!(alpha > 0.0f)) return;  // also rejects NaN
    alpha = std::min(alpha, 1.0f);
    uint8_t* p = &pixels_[(static_cast<size_t>(y) * width_ + x) * 3];
    const uint8_t src[3] = {color.r, color.g, color.b};
    for (int c = 0; c < 3; ++c)
        p[c] = static_cast<uint8_t>(std::lround(p[c] + (src[c] - p[c]) * alpha));
}

void Image::drawLine(float x0, float y0, float x1, float y1, Rgb color, float thickness,
                     bool antialias) {
    if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1) ||
        !std::isfinite(thickness))
        return;
    const float half = std::max(thickness, 0.5f) * 0.5f;
    const float pad = half + 1.0f;
    const int xa = std::max(0, static_cast<int>(std::floor(std::min(x0, x1) - pad)));
    const int xb = std::min(width_ - 1, static_cast<int>(std::ceil(std::max(x0, x1) + pad)));
    const int ya = std::max(0, static_cast<int>(std::floor(std::min(y0, y1) - pad)));
    const int yb = std::min(height_ - 1, static_cast<int>(std::ceil(std::max(y0, y1) + pad)));
    const float dx = x1 - x0, dy = y1 - y0;
    const float len2 = dx * dx + dy * dy;
    // Coverage from the distance of each pixel centre to the segment (a capsule).
    for (int y = ya; y <= yb; ++y) {
        for (int x = xa; x <= xb; ++x) {
            const float px = x + 0.5f - x0, py = y + 0.5f - y0;
            float t = len2 > 0.0f ? (px * dx + py * dy) / len2 : 0.0f;
            t = std::clamp(t, 0.0f, 1.0f);
            const float ex = px - t * dx, ey = py - t * dy;
            const float d = std::sqrt(ex * ex + ey * ey);
            const float coverage =
                antialias ? std::clamp(half + 0.5f - d, 0.0f, 1.0f) : (d <= half ? 1.0f : 0.0f);
            if (coverage > 0.0f) blendPixel(x, y, color, coverage);
        }
    }
}

void Image::fillCircle(float cx, float cy, float radius, Rgb color, bool antialias) {
    drawLine(cx, cy, cx, cy, color, 2.0f * radius, antialias);
}

void Image::fillRect(float x0, float y0, float x1, float y1, Rgb color) {
    if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1))
        return;
    const auto lo = [](float v, int limit) {
        return std::clamp(static_cast<int>(std::ceil(v - 0.5f)), 0, limit);
    };
    const int xa = lo(std::min(x0, x1), width_), xb = lo(std::max(x0, x1), width_);
    const int ya = lo(std::min(y0, y1), height_), yb = lo(std::max(y0, y1), height_);
    for (int y = ya; y < yb; ++y)
        for (int x = xa; x < xb; ++x) setPixel(x, y, color);
}

void Image::drawRect(float x0, float y0, float x1, float y1, Rgb color, float thickness) {
    drawLine(x0, y0, x1, y0, color, thickness, false);
    drawLine(x1, y0, x1, y1, color, thickness, false);
    drawLine(x1, y1, x0, y1, color, thickness, false);
    drawLine(x0, y1, x0, y0, color, thickness, false);
}

void Image::drawText(float x, float y, std::string_view text, Rgb color, float scale) {
    if (!std::isfinite(scale) || scale <= 0.0f || !std::isfinite(x) || !std::isfinite(y)) return;
    std::string clean = sanitizeText(text);
    // 4096 characters need at most ~ 4096 * 8 quads of 64 bytes; the font stops at the buffer end.
    std::vector<char> buffer(4096 * 8 * 64);
    const int quads = stb_easy_font_print(0.0f, 0.0f, clean.data(), nullptr, buffer.data(),
                                          static_cast<int>(buffer.size()));
    // Each quad is 4 vertices of {float x, y, z; uint8 rgba[4]}, axis-aligned.
    for (int q = 0; q < quads; ++q) {
        const float* v0 = reinterpret_cast<const float*>(buffer.data() + q * 64);
        const float* v2 = reinterpret_cast<const float*>(buffer.data() + q * 64 + 32);
        fillRect(x + v0[0] * scale, y + v0[1] * scale, x + v2[0] * scale, y + v2[1] * scale, color);
    }
}

float Image::textWidth(std::string_view text, float scale) {
    std::string clean = sanitizeText(text);
    return static_cast<float>(stb_easy_font_width(clean.data())) * scale;
}

float Image::textHeight(std::string_view text, float scale) {
    std::string clean = sanitizeText(text);
    return static_cast<float>(stb_easy_font_height(clean.data())) * scale;
}

std::string encodePng(const Image& image) {
    if (image.width() < 1) throw std::invalid_argument("cannot encode an empty image as PNG");
    std::string bytes;
    const auto append = [](void* context, void* data, int size) {
        static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                                   static_cast<size_t>(size));
    };
    const int ok = stbi_write_png_to_func(append, &bytes, image.width(), image.height(), 3,
                                          image.pixels().data(), image.width() * 3);
    if (!ok) throw std::runtime_error("PNG encoding failed");
    return bytes;
}

void savePng(const Image& image, const std::filesystem::path& path) {
    writeFileAtomically(path, encodePng(image));
}

}  // namespace come
