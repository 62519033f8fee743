// The diagnostic raster: drawing lands where asked, clips off-image, and the PNG round-trips.
#include "come/skeleton/image.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "support/shared_dir.hpp"

namespace {

TEST(Image, RejectsBadSizes) {
    EXPECT_THROW(come::Image(0, 10), std::invalid_argument);
    EXPECT_THROW(come::Image(10, come::Image::kMaxSide + 1), std::invalid_argument);
}

TEST(Image, LineCoversItsPixelsAndNotOthers) {
    come::Image image(40, 20, come::colors::kWhite);
    image.drawLine(5, 10, 35, 10, come::colors::kRed, 3.0f);
    const come::Rgb on = image.pixel(20, 10);
    EXPECT_EQ(on.r, come::colors::kRed.r);
    EXPECT_EQ(on.g, come::colors::kRed.g);
    const come::Rgb off = image.pixel(20, 2);
    EXPECT_EQ(off.r, 255);
    EXPECT_EQ(off.g, 255);
    // The anti-aliased edge is a mix, not a hard step.
    const come::Rgb edge = image.pixel(20, 11);
    const come::Rgb beyond = image.pixel(20, 12);
    EXPECT_GT(beyond.g, on.g);
    EXPECT_GE(beyond.g, edge.g);
}

TEST(Image, ClipsOffImageDrawing) {
    come::Image image(10, 10);
    image.drawLine(-100, -100, 200, 200, come::colors::kBlack, 2.0f);
    image.fillCircle(-5, 5, 3, come::colors::kBlack);
    image.fillRect(-20, -20, 3, 3, come::colors::kBlue);
    EXPECT_EQ(image.pixel(1, 1).b, come::colors::kBlue.b);
    EXPECT_EQ(image.pixel(1, 1).r, come::colors::kBlue.r);
    EXPECT_THROW(image.pixel(10, 0), std::out_of_range);
}

TEST(Image, TextDrawsInkInsideItsBox) {
    come::Image image(200, 40);
    image.drawText(10, 10, "Walk 123", come::colors::kBlack, 2.0f);
    const float w = come::Image::textWidth("Walk 123", 2.0f);
    EXPECT_GT(w, 40.0f);
    int ink = 0, outside = 0;
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 200; ++x) {
            if (image.pixel(x, y).r > 100) continue;
            ++ink;
            if (x < 10 || x > 10 + w + 2 || y < 8 || y > 10 + 2 * 12) ++outside;
        }
    EXPECT_GT(ink, 50);
    EXPECT_EQ(outside, 0);
}

TEST(Image, SavesAValidPng) {
    come::Image image(33, 17, come::colors::kGreen);
    const auto path = come::test::scratchDir("png") / "out.png";
    come::savePng(image, path);
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    const std::string bytes = s.str();
    ASSERT_GT(bytes.size(), 24u);
    EXPECT_EQ(bytes.substr(1, 3), "PNG");
    // IHDR width and height, big-endian.
    const auto be32 = [&](size_t at) {
        return (static_cast<unsigned char>(bytes[at]) << 24) |
               (static_cast<unsigned char>(bytes[at + 1]) << 16) |
               (static_cast<unsigned char>(bytes[at + 2]) << 8) |
               static_cast<unsigned char>(bytes[at + 3]);
    };
    EXPECT_EQ(be32(16), 33u);
    EXPECT_EQ(be32(20), 17u);
    // A regular file where the folder should be: the error is reported, nothing is left behind.
    EXPECT_THROW(come::savePng(image, path / "inside.png"), std::runtime_error);
}

}  // namespace
