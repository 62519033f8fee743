#pragma once
// A small 8-bit RGB raster for diagnostic pictures (contact sheets of motions, loss plots):
// anti-aliased thick lines, filled circles and rectangles, a built-in bitmap font and PNG output.
// Coordinates are in pixels, origin top-left, x right, y down; everything drawn off the image
// is clipped.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace come {

struct Rgb {
    uint8_t r = 0, g = 0, b = 0;
};

namespace colors {
inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};
inline constexpr Rgb kGrey{128, 128, 128};
inline constexpr Rgb kLightGrey{215, 215, 215};
inline constexpr Rgb kRed{210, 40, 40};
inline constexpr Rgb kBlue{40, 90, 210};
inline constexpr Rgb kGreen{40, 160, 70};
inline constexpr Rgb kOrange{235, 140, 30};
}  // namespace colors

class Image {
  public:
    static constexpr int kMaxSide = 16384;  // bounds memory: at most 16384^2 * 3 bytes

    Image() = default;
    // Throws std::invalid_argument for sides outside [1, kMaxSide].
    Image(int width, int height, Rgb background = colors::kWhite);

    int width() const { return width_; }
    int height() const { return height_; }
    // Row-major RGB bytes, width * height * 3.
    const std::vector<uint8_t>& pixels() const { return pixels_; }
    Rgb pixel(int x, int y) const;  // throws std::out_of_range off the image

    void fill(Rgb color);
    void setPixel(int x, int y, Rgb color);  // clipped
    // Mixes `color` into the pixel with weight `alpha` in [0, 1] (clipped).
    void blendPixel(int x, int y, Rgb color, float alpha);

    // A segment of the given thickness with round caps; `antialias` softens its edge by one pixel.
    void drawLine(float x0, float y0, float x1, float y1, Rgb color, float thickness = 1.0f,
                  bool antialias = true);
    void fillCircle(float cx, float cy, float radius, Rgb color, bool antialias = true);
    // Fills the pixels whose centres lie in [x0, x1) x [y0, y1).
    void fillRect(float x0, float y0, float x1, float y1, Rgb color);
    void drawRect(float x0, float y0, float x1, float y1, Rgb color, float thickness = 1.0f);

    // Text in stb_easy_font's bitmap font, top-left at (x, y); `scale` 1 is about 7 px tall
    // capitals. Printable ASCII only; other bytes are drawn as '?'. Newlines start new lines.
    void drawText(float x, float y, std::string_view text, Rgb color, float scale = 1.0f);
    static float textWidth(std::string_view text, float scale = 1.0f);
    static float textHeight(std::string_view text, float scale = 1.0f);

  private:
    int width_ = 0, height_ = 0;
    std::vector<uint8_t> pixels_;
};

// PNG bytes of the image (8-bit RGB).
std::string encodePng(const Image& image);
// Writes the PNG atomically (temporary file + rename); errors name the path.
void savePng(const Image& image, const std::filesystem::path& path);

}  // namespace come
