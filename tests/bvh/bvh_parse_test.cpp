// Parser behaviour on the variants real files use and on hostile input: every error is a
// std::runtime_error "name:line: message", nothing crashes, nothing allocates unbounded memory.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "come/skeleton/bvh.hpp"
#include "support/expect_error.hpp"

namespace {

const std::string kSmall =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0 90 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Leg\n"
    "\t{\n"
    "\t\tOFFSET 10 -40 0\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 -45 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.0333333\n"
    "0 90 0 0 0 0 10 0 0\n"    // line 19
    "1 91 2 5 0 0 -10 0 0\n";  // line 20

// Runs the parser and returns the error message ("" when it parsed).
std::string errorOf(const std::string& text, const come::BvhLimits& limits = {}) {
    try {
        come::parseBvh(text, "t.bvh", limits);
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

// The error must start with "t.bvh:<line>: " and contain `part`.
void expectError(const std::string& text, int line, const std::string& part,
                 const come::BvhLimits& limits = {}) {
    const std::string message = errorOf(text, limits);
    SCOPED_TRACE(message);
    ASSERT_FALSE(message.empty()) << "parsed without error";
    EXPECT_EQ(message.rfind("t.bvh:" + std::to_string(line) + ": ", 0), 0u);
    EXPECT_NE(message.find(part), std::string::npos);
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
}

TEST(BvhParse, SmallFile) {
    const auto clip = come::parseBvh(kSmall, "small");
    ASSERT_EQ(clip.joints.size(), 2u);
    EXPECT_EQ(clip.joints[0].name, "Hips");
    EXPECT_EQ(clip.joints[1].name, "Leg");
    EXPECT_EQ(clip.joints[1].parent, 0);
    EXPECT_EQ(clip.joints[1].offset, glm::vec3(10, -40, 0));
    EXPECT_TRUE(clip.joints[1].hasEndSite);
    EXPECT_FALSE(clip.joints[0].hasEndSite);
    EXPECT_EQ(clip.joints[1].endSiteOffset, glm::vec3(0, -45, 0));
    EXPECT_EQ(clip.joints[0].channels.front(), come::BvhChannel::Xposition);
    EXPECT_EQ(clip.joints[1].channels.front(), come::BvhChannel::Zrotation);
    EXPECT_EQ(clip.frames, 2);
    EXPECT_DOUBLE_EQ(clip.frameTime, 0.0333333);
    EXPECT_EQ(clip.channelCount(), 9);
    ASSERT_EQ(clip.motion.size(), 18u);
    EXPECT_EQ(clip.frame(1)[1], 91.0f);
    EXPECT_EQ(clip.frame(1)[6], -10.0f);
    EXPECT_EQ(clip.findJoint("Leg"), 1);
    EXPECT_EQ(clip.findJoint("leg"), -1);
}

TEST(BvhParse, CrlfTabsScientificAndLabelVariants) {
    std::string crlf;
    for (char c : kSmall) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    const auto a = come::parseBvh(crlf, "crlf");
    const auto b = come::parseBvh(kSmall, "lf");
    EXPECT_EQ(a.motion, b.motion);
    EXPECT_EQ(a.joints.size(), b.joints.size());
    // Lone CR line breaks count as lines too: an error lands on the right line.
    std::string cr;
    for (char c : kSmall) cr += c == '\n' ? '\r' : c;
    EXPECT_EQ(come::parseBvh(cr, "cr").motion, b.motion);
    EXPECT_EQ(errorOf(replaced(cr, "-10 0 0", "-10 0")).rfind("t.bvh:20: ", 0), 0u);

    std::string sci = replaced(kSmall, "1 91 2 5", "1.0E+00 9.1e1 +2 5e-0");
    sci = replaced(sci, "OFFSET 10 -40 0", "OFFSET 1.0e1 -4E1 -0");
    sci = replaced(sci, "Frame Time: 0.0333333", "Frame Time:\t3.33333e-02");
    sci = replaced(sci, "0 90 0 0 0 0 10 0 0", "0 90 0 0 0 1e-50 10 0 0");  // underflow -> 0
    const auto s = come::parseBvh(sci, "sci");
    EXPECT_EQ(s.motion, b.motion);
    EXPECT_EQ(s.joints[1].offset, b.joints[1].offset);
    EXPECT_DOUBLE_EQ(s.frameTime, 0.0333333);

    for (const char* label : {"Frame Time: 0.25", "Frame Time:0.25", "FrameTime: 0.25",
                              "frame time = 0.25", "Frame  Time :  0.25  ", "FRAME TIME:\t0.25"}) {
        const auto clip = come::parseBvh(replaced(kSmall, "Frame Time: 0.0333333", label), label);
        EXPECT_DOUBLE_EQ(clip.frameTime, 0.25) << label;
    }
    for (const char* label : {"Frames:2", "Frames =\t2", "FRAMES: 2", "Frames : 2"}) {
        EXPECT_EQ(come::parseBvh(replaced(kSmall, "Frames: 2", label), label).frames, 2) << label;
    }
    // Blank lines and trailing whitespace anywhere, a byte-order mark, keywords in other case,
    // "{" on the name line, a name with a space.
    std::string loose = "\xEF\xBB\xBF" + replaced(kSmall, "ROOT Hips\n{", "root  Hips {  ");
    loose = replaced(loose, "JOINT Leg", "JOINT Left Leg");
    loose = replaced(loose, "MOTION\n", "\n\nMOTION  \n\n");
    loose += "\n   \n\t\n";
    const auto l = come::parseBvh(loose, "loose");
    EXPECT_EQ(l.joints[0].name, "Hips");
    EXPECT_EQ(l.joints[1].name, "Left Leg");
    EXPECT_EQ(l.motion, b.motion);
}

TEST(BvhParse, ZeroAndPartialChannelCounts) {
    const std::string text =
        "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 0\n JOINT a\n {\n  OFFSET 1 0 0\n"
        "  CHANNELS 2 Yrotation Xposition\n }\n JOINT b\n {\n  OFFSET 0 1 0\n  CHANNELS 4 "
        "zrotation XROTATION Zposition Yrotation\n }\n}\nMOTION\nFrames: 1\nFrame Time: 1\n"
        "1 2 3 4 5 6\n";
    const auto clip = come::parseBvh(text, "partial");
    EXPECT_EQ(clip.channelCount(), 6);
    EXPECT_EQ(clip.joints[1].channels[1], come::BvhChannel::Xposition);
    EXPECT_EQ(clip.joints[2].channels[3], come::BvhChannel::Yrotation);
    // Zero frames is a valid (empty) clip.
    const auto empty = come::parseBvh(
        "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 0\n"
        "Frame Time: 0.1\n",
        "empty");
    EXPECT_EQ(empty.frames, 0);
    EXPECT_TRUE(empty.motion.empty());
}

TEST(BvhParse, ErrorsNameFileAndLine) {
    // Motion section: too few / too many values, too few / too many frames, bad numbers.
    expectError(replaced(kSmall, "-10 0 0\n", "-10 0\n"), 20, "frame 1 has 8 values, expected 9");
    expectError(replaced(kSmall, "-10 0 0\n", "-10 0 0 4\n"), 20, "more than 9 values");
    // (Blank lines keep the size bound below from refusing it earlier.)
    expectError(replaced(kSmall, "Frames: 2", "Frames: 3") + std::string(20, '\n'), 41,
                "file ends after 2 of 3 frames");
    expectError(replaced(kSmall, "Frames: 2", "Frames: 3"), 17, "needs at least 53 bytes");
    expectError(replaced(kSmall, "Frames: 2", "Frames: 1"), 20, "more frame lines");
    expectError(kSmall + "\n\n5 5 5 5 5 5 5 5 5\n", 23, "more frame lines");
    expectError(replaced(kSmall, "1 91", "1 nan"), 20, "not finite");
    expectError(replaced(kSmall, "1 91", "1 -inf"), 20, "not finite");
    expectError(replaced(kSmall, "1 91", "1 9.1.1"), 20, "malformed number '9.1.1'");
    expectError(replaced(kSmall, "1 91", "1 0x10"), 20, "malformed number");
    expectError(replaced(kSmall, "1 91", "1 1e39"), 20, "out of float range");
    expectError(replaced(kSmall, "1 91", "1 1e999"), 20, "out of range");
    expectError(replaced(kSmall, "1 91", "1 ,5"), 20, "malformed number");
    expectError(replaced(kSmall, "1 91", std::string("1 9\0", 4) + "1"), 20,
                "malformed number '9\\x001'");
    // Header of the motion section.
    expectError(replaced(kSmall, "Frames: 2", "Frames: two"), 17, "malformed integer 'two'");
    expectError(replaced(kSmall, "Frames: 2", "Frames: -2"), 17, "negative frame count");
    expectError(replaced(kSmall, "Frames: 2", "Frames: 99999999999999999999"), 17, "out of range");
    expectError(replaced(kSmall, "Frames: 2", "Frames: 99999999"), 17,
                "exceeds the limit of 1048576");
    expectError(replaced(kSmall, "Frames: 2", "Frames: 1000000"), 17, "follow (truncated file?)");
    expectError(replaced(kSmall, "Frames: 2", "Frame: 2"), 17, "expected 'Frames: N'");
    expectError(replaced(kSmall, "Frame Time: 0.0333333", "Frame Time: 0"), 18, "must be positive");
    expectError(replaced(kSmall, "Frame Time: 0.0333333", "Frame Time: -1"), 18,
                "must be positive");
    expectError(replaced(kSmall, "Frame Time: 0.0333333", "Frame Time: nan"), 18, "not finite");
    expectError(replaced(kSmall, "Frame Time: 0.0333333", "Frame Rate: 30"), 18,
                "expected 'Frame Time");
    expectError(kSmall.substr(0, kSmall.find("Frames")), 17, "missing 'Frames:'");
    expectError(kSmall.substr(0, kSmall.find("Frame Time")), 18, "missing 'Frame Time:'");
    expectError(replaced(kSmall, "MOTION", "MOTION 3"), 16, "after MOTION");
    // Hierarchy.
    expectError("", 1, "expected HIERARCHY");
    expectError(
        "\x7f"
        "ELF\x01\x02",
        1, "expected HIERARCHY at the start, found '\\x7fELF\\x01\\x02'");
    expectError("HIERARCHY\n", 2, "end of file before MOTION");
    expectError("HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 1\n", 2, "MOTION before any ROOT");
    expectError(kSmall.substr(0, kSmall.find("\t\tEnd Site")), 10,
                "end of file inside joint 'Leg'");
    expectError(replaced(kSmall, "ROOT Hips\n{", "ROOT Hips\n"), 4,
                "expected '{' after ROOT 'Hips'");
    expectError(replaced(kSmall, "ROOT Hips", "ROOT"), 2, "ROOT without a joint name");
    expectError(replaced(kSmall, "\t}\n}\nMOTION", "\t}\nMOTION"), 15,
                "unexpected 'MOTION' inside joint 'Hips'");
    expectError(replaced(kSmall, "\t}\n}\nMOTION", "\t}\n}\n}\nMOTION"), 16,
                "expected ROOT or MOTION, found '}'");
    expectError(replaced(kSmall, "CHANNELS 3 Zrotation", "CHANNELS 7 Zrotation"), 9,
                "outside 0..6");
    expectError(replaced(kSmall, "CHANNELS 3 Zrotation", "CHANNELS -1 Zrotation"), 9,
                "outside 0..6");
    expectError(replaced(kSmall, "Xrotation Yrotation\n\t\tEnd", "Xrotation Zrotation\n\t\tEnd"), 9,
                "'Zrotation' repeated");
    expectError(replaced(kSmall, "Xrotation Yrotation\n\t\tEnd", "Xrotation Wrotation\n\t\tEnd"), 9,
                "unknown channel 'Wrotation'");
    expectError(replaced(kSmall, "OFFSET 10 -40 0", "OFFSET 10 -40"), 9,
                "malformed number 'CHANNELS'");
    expectError(replaced(kSmall, "OFFSET 10 -40 0", "OFFSET 10 -40 nan"), 8, "not finite");
    expectError(replaced(kSmall, "OFFSET 10 -40 0", "OFFSET 10 -40 0\n\t\tOFFSET 1 2 3"), 9,
                "second OFFSET");
    expectError(replaced(kSmall, "\t\tOFFSET 10 -40 0\n", ""), 13, "'Leg' has no OFFSET");
    expectError(replaced(kSmall, "End Site", "End Sight"), 10, "expected 'Site' after 'End'");
    expectError(replaced(kSmall, "\t\t\tOFFSET 0 -45 0\n", ""), 12, "expected OFFSET, found '}'");
    expectError(replaced(kSmall, "OFFSET 0 -45 0", "OFFSET 0 -45 0 1"), 12,
                "expected '}', found '1'");
    expectError(replaced(kSmall, "Leg\n", "Leg}\n"), 6, "contains a brace");
}

TEST(BvhParse, SizeLimits) {
    // Deep nesting is refused at the limit instead of recursing.
    std::string deep = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\n";
    for (int i = 1; i < 100000; ++i) deep += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n";
    expectError(deep, 2 + 3 * 256, "nested deeper than 256");
    come::BvhLimits limits;
    limits.maxJoints = 3;
    std::string wide = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\n";
    for (int i = 0; i < 5; ++i) wide += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n}\n";
    expectError(wide, 13, "more than 3 joints", limits);
    limits = {};
    limits.maxValues = 17;
    expectError(kSmall, 17, "exceeds the limit of 17 values", limits);
    limits.maxValues = 18;
    EXPECT_EQ(errorOf(kSmall, limits), "");
    limits = {};
    limits.maxFrames = 1;
    expectError(kSmall, 17, "exceeds the limit of 1 frames", limits);
    // Without channels no byte count bounds the frames; the frame limit still does.
    expectError(
        "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\n}\nMOTION\nFrames: 2000000000\nFrame Time: 1\n", 7,
        "exceeds the limit of 1048576 frames");
    // One channel: 2 bytes a frame would let a 32 MB file become a 4.4 GB joint clip.
    expectError(
        "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\n"
        "Frames: 2000000\nFrame Time: 1\n",
        8, "exceeds the limit of 1048576 frames");
    // ... and a tighter one: 16 M frames of a 2.6 KB Bandai skeleton without channels made
    // `come render` allocate 7 GB of joint positions.
    const std::string still =
        "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 1000000\n"
        "Frame Time: 1\n";
    expectError(still, 8, "without any channels exceeds the limit of 65536 frames");
    EXPECT_EQ(come::parseBvh(replaced(still, "1000000", "65536"), "still").frames, 65536);
    limits = {};
    limits.maxFramesWithoutChannels = 3;
    expectError(replaced(still, "1000000", "4"), 8, "limit of 3 frames", limits);
}

TEST(BvhParse, ReadFileNamesPathAndBoundsSize) {
    come::test::expectThrowNaming([] { come::readBvh("/nonexistent/x.bvh"); },
                                  "/nonexistent/x.bvh");
    come::BvhLimits limits;
    limits.maxFileBytes = 10;
    const auto path = std::filesystem::temp_directory_path() /
                      ("come-bvh-limit-" +
                       std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".bvh");
    come::writeBvh(path, come::parseBvh(kSmall, "small"));
    EXPECT_EQ(come::readBvh(path).frames, 2);
    try {
        come::readBvh(path, limits);
        ADD_FAILURE() << "size limit ignored";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
    std::filesystem::remove(path);
}

TEST(BvhWrite, RefusesInvalidClips) {
    auto clip = come::parseBvh(kSmall, "small");
    auto bad = clip;
    bad.joints[1].name = "left leg";
    EXPECT_THROW(come::formatBvh(bad), std::runtime_error);
    bad = clip;
    bad.joints[1].name = "Hips";
    EXPECT_THROW(come::formatBvh(bad), std::runtime_error);
    bad = clip;
    bad.motion.pop_back();
    EXPECT_THROW(come::formatBvh(bad), std::runtime_error);
    bad = clip;
    bad.motion[3] = std::nanf("");
    EXPECT_THROW(come::formatBvh(bad), std::runtime_error);
    bad = clip;
    bad.frameTime = 0;
    EXPECT_THROW(come::formatBvh(bad), std::runtime_error);
    bad = clip;
    bad.joints[1].parent = 1;
    EXPECT_THROW(come::formatBvh(bad), std::runtime_error);
    bad = clip;
    bad.joints[1].channels.push_back(come::BvhChannel::Zrotation);
    bad.motion.resize(20);
    EXPECT_THROW(come::formatBvh(bad), std::runtime_error);
    // Not depth-first: c's parent a is closed once root b starts.
    come::BvhClip order;
    order.frameTime = 1;
    order.joints = {
        {"a", -1, {}, {}, false, {}}, {"b", -1, {}, {}, false, {}}, {"c", 0, {}, {}, false, {}}};
    EXPECT_THROW(come::formatBvh(order), std::runtime_error);
    // A failed write leaves no file behind.
    const auto dir = std::filesystem::temp_directory_path() / "come-bvh-nofile";
    std::filesystem::create_directories(dir);
    EXPECT_THROW(come::writeBvh(dir / "x.bvh", bad), std::runtime_error);
    EXPECT_FALSE(std::filesystem::exists(dir / "x.bvh"));
    std::filesystem::remove_all(dir);
}

TEST(BvhWrite, FormatIsStandardAndExact) {
    auto clip = come::parseBvh(kSmall, "small");
    clip.motion[4] = 0.1f;
    clip.motion[5] = -1.5e-7f;
    clip.joints[0].offset.x = 1.0f / 3.0f;
    const std::string text = come::formatBvh(clip);
    EXPECT_NE(text.find("HIERARCHY\nROOT Hips\n{\n  OFFSET 0.33333334 90 0\n  CHANNELS 6 Xposition "
                        "Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT Leg\n  {\n"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("    End Site\n    {\n      OFFSET 0 -45 0\n    }\n  }\n}\nMOTION\n"
                        "Frames: 2\nFrame Time: 0.0333333\n0 90 0 0 0.1 -1.5e-07 10 0 0\n"),
              std::string::npos)
        << text;
    const auto again = come::parseBvh(text, "again");
    EXPECT_EQ(again.motion, clip.motion);  // bit-exact, not only within 1e-5
    EXPECT_EQ(again.joints[0].offset, clip.joints[0].offset);
    EXPECT_EQ(again.frameTime, clip.frameTime);
}

}  // namespace
