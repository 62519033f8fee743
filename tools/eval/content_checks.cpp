#include "eval/content_checks.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

namespace come::eval {

namespace {

// Thresholds, calibrated on the real takes (the card's "Per-content checks" has the rates).
constexpr float kWalkMetres = 1.0f;     // net travel of a walk or a run
constexpr float kRunSpeed = 1.7f;       // m/s of pelvis path: above, a run (walks reach 1.9)
constexpr float kRunFlight = 0.10f;     // or this fraction of frames with both feet up
constexpr float kTurnDegrees = 45.0f;   // a turn
constexpr float kStraightTurn = 30.0f;  // walks that should not turn stay within this
constexpr float kSideDegrees = 15.0f;   // walk-left/right: travel at least this far off forward
constexpr float kInPlaceMetres = 1.0f;  // bows, punches, ...: net travel below this
constexpr float kLeanDegrees = 30.0f;   // a bow's (arms down) or a call's (arms up) lean
constexpr float kAboveHead = 0.10f;     // fraction of frames with a wrist above the head
constexpr int kWaveSwings = 3;          // side-to-side swings of a waving wrist
constexpr float kReach = 0.15f;         // fraction of frames with the arm held out (guide)
constexpr int kPunches = 3;
constexpr int kSlashMaxSwings = 10;
constexpr float kKickHeight = 0.45f;  // metres of ankle above the floor, in front of the body
constexpr float kDanceWrists = 1.0f, kDanceAnkles = 0.6f;  // m/s relative to the pelvis
constexpr float kDanceStraightness = 0.6f;

float travelDegrees(const ContentMeasures& m) {  // direction of travel, + to the left
    return std::atan2(m.lateral, m.forward) * 57.29577951308232f;
}
float netMetres(const ContentMeasures& m) {
    return std::hypot(m.forward, m.lateral);
}
bool running(const ContentMeasures& m) {
    return m.speed >= kRunSpeed || m.flight >= kRunFlight;
}
bool inPlace(const ContentMeasures& m) {
    return netMetres(m) < kInPlaceMetres;
}

bool walk(const ContentMeasures& m) {
    return m.forward >= kWalkMetres && !running(m);
}
bool run(const ContentMeasures& m) {
    return m.forward >= kWalkMetres && running(m);
}
bool walkBack(const ContentMeasures& m) {
    return m.forward <= -kWalkMetres && std::fabs(m.turnDegrees) < kStraightTurn;
}
bool walkLeft(const ContentMeasures& m) {
    return netMetres(m) >= kWalkMetres && travelDegrees(m) >= kSideDegrees &&
           travelDegrees(m) <= 135.0f && std::fabs(m.turnDegrees) < kStraightTurn;
}
bool walkRight(const ContentMeasures& m) {
    return netMetres(m) >= kWalkMetres && travelDegrees(m) <= -kSideDegrees &&
           travelDegrees(m) >= -135.0f && std::fabs(m.turnDegrees) < kStraightTurn;
}
bool turnLeft(const ContentMeasures& m) {
    return m.turnDegrees > kTurnDegrees;
}
bool turnRight(const ContentMeasures& m) {
    return m.turnDegrees < -kTurnDegrees;
}
bool bow(const ContentMeasures& m) {
    return m.leanArmsDown >= kLeanDegrees && inPlace(m);
}
bool raiseRight(const ContentMeasures& m) {
    return m.aboveHeadRight >= kAboveHead && m.aboveHeadLeft < kAboveHead;
}
bool raiseLeft(const ContentMeasures& m) {
    return m.aboveHeadLeft >= kAboveHead && m.aboveHeadRight < kAboveHead;
}
bool raiseBoth(const ContentMeasures& m) {
    return m.aboveHeadBoth >= kAboveHead;
}
bool waveRight(const ContentMeasures& m) {
    return m.swingsRight >= kWaveSwings && m.swingsLeft < kWaveSwings;
}
bool waveLeft(const ContentMeasures& m) {
    return m.swingsLeft >= kWaveSwings && m.swingsRight < kWaveSwings;
}
bool waveBoth(const ContentMeasures& m) {
    return m.swingsLeft >= kWaveSwings && m.swingsRight >= kWaveSwings;
}
bool guide(const ContentMeasures& m) {
    return m.reachRight >= kReach && m.reachLeft < kReach && m.aboveHeadRight < kAboveHead &&
           inPlace(m);
}
bool call(const ContentMeasures& m) {
    return m.leanArmsUp >= kLeanDegrees && inPlace(m);
}
bool punch(const ContentMeasures& m) {
    return m.punches >= kPunches && inPlace(m);
}
bool kick(const ContentMeasures& m) {
    return m.kickHeight >= kKickHeight;
}
bool slash(const ContentMeasures& m) {
    // Hands waving above the head can brush together and drop: a sword does not swing 10 times.
    return m.slashes >= 1 && m.swingsRight < kSlashMaxSwings && m.swingsLeft < kSlashMaxSwings;
}
bool dance(const ContentMeasures& m) {
    return m.wristActivity >= kDanceWrists && m.ankleActivity >= kDanceAnkles &&
           m.straightness < kDanceStraightness;
}

}  // namespace

const std::vector<ContentCheck>& contentChecks() {
    static const std::vector<ContentCheck> checks = {
        {"walk",
         "the pelvis travels at least 1 m forward slower than 1.7 m/s, never both feet off the "
         "floor for 10% of the frames",
         walk},
        {"run",
         "the pelvis travels at least 1 m forward at 1.7 m/s or more, or with both feet off the "
         "floor in 10% of the frames",
         run},
        {"walk-back", "the pelvis travels at least 1 m backwards without turning round", walkBack},
        {"walk-left",
         "the pelvis travels at least 1 m at least 15 degrees left of forward, the heading turning "
         "less than 30 degrees",
         walkLeft},
        {"walk-right",
         "the pelvis travels at least 1 m at least 15 degrees right of forward, the heading "
         "turning less than 30 degrees",
         walkRight},
        {"turn-left", "the heading turns more than 45 degrees to the left", turnLeft},
        {"turn-right", "the heading turns more than 45 degrees to the right", turnRight},
        {"bow",
         "the head leans at least 30 degrees forward over the pelvis with both wrists below the "
         "chest, the pelvis staying within 1 m",
         bow},
        {"raise-right-hand",
         "the right wrist is above the head in at least 10% of the frames, the left one in fewer",
         raiseRight},
        {"raise-left-hand",
         "the left wrist is above the head in at least 10% of the frames, the right one in fewer",
         raiseLeft},
        {"raise-both-hands", "both wrists are above the head in at least 10% of the frames",
         raiseBoth},
        {"wave-right-hand",
         "the right wrist, raised above its elbow and the chest, swings side to side by 8 cm or "
         "more at least 3 times (the left one does not)",
         waveRight},
        {"wave-left-hand",
         "the left wrist, raised above its elbow and the chest, swings side to side by 8 cm or "
         "more at least 3 times (the right one does not)",
         waveLeft},
        {"wave-both-hands",
         "both wrists, raised above their elbows and the chest, swing side to side by 8 cm or more "
         "at least 3 times",
         waveBoth},
        {"guide",
         "the right wrist is held out 40 cm or more from its shoulder, between hip and head "
         "height, in 15% of the frames (the left one is not), the pelvis staying within 1 m",
         guide},
        {"call",
         "the head leans at least 30 degrees forward over the pelvis with both wrists above the "
         "chest (hands at the mouth), the pelvis staying within 1 m",
         call},
        {"punch",
         "a single wrist shoots 30 cm in front of the chest at 1.5 m/s or more at least 3 times, "
         "the "
         "pelvis staying within 1 m",
         punch},
        {"kick",
         "an ankle rises 45 cm above the floor at least 20 cm in front of the pelvis while the "
         "other foot stands",
         kick},
        {"slash",
         "both wrists, above the head and within 20 cm of each other, come down 50 cm within half "
         "a second, fewer than 10 side swings of either wrist (not a wave)",
         slash},
        {"dance",
         "wrists and ankles move fast relative to the pelvis (1.0 and 0.6 m/s on average) and the "
         "pelvis path is not a straight line",
         dance},
    };
    return checks;
}

bool isContentCheck(const std::string& name) {
    for (const auto& c : contentChecks())
        if (c.name == name) return true;
    return false;
}

const ContentCheck& contentCheck(const std::string& name) {
    for (const auto& c : contentChecks())
        if (c.name == name) return c;
    std::string known;
    for (const auto& c : contentChecks()) known += (known.empty() ? "" : ", ") + c.name;
    throw std::invalid_argument("unknown content check '" + name + "' (known: " + known + ")");
}

std::vector<std::string> checksOfContent(const std::string& content) {
    static const std::map<std::string, std::vector<std::string>> table = {
        {"walk", {"walk"}},
        {"run", {"run"}},
        {"dash", {"run"}},
        {"walk-back", {"walk-back"}},
        {"walk-left", {"walk-left"}},
        {"walk-right", {"walk-right"}},
        {"walk-turn-left", {"walk", "turn-left"}},
        {"walk-turn-right", {"walk", "turn-right"}},
        {"bow", {"bow"}},
        {"bye", {"wave-right-hand"}},
        {"byebye", {"wave-both-hands"}},
        {"guide", {"guide"}},
        {"respond", {"raise-left-hand"}},
        {"call", {"call"}},
        {"punch", {"punch"}},
        {"kick", {"kick"}},
        {"slash", {"slash"}},
        {"dance-long", {"dance"}},
        {"dance-short", {"dance"}},
        {"wave-both-hands", {"wave-both-hands"}},
        {"wave-left-hand", {"wave-left-hand"}},
        {"wave-right-hand", {"wave-right-hand"}},
        {"raise-up-both-hands", {"raise-both-hands"}},
        {"raise-up-left-hand", {"raise-left-hand"}},
        {"raise-up-right-hand", {"raise-right-hand"}},
    };
    const auto it = table.find(content);
    return it == table.end() ? std::vector<std::string>{} : it->second;
}

bool passesChecks(const ContentMeasures& m, const std::vector<std::string>& checks) {
    for (const auto& name : checks)
        if (!contentCheck(name).passes(m)) return false;
    return true;
}

}  // namespace come::eval
