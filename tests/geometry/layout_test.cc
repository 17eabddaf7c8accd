// Layout parsing and validation (docs/model.md#world-and-obstacles,
// docs/layouts.md).
#include "geometry/layout.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"

namespace auvhunt::geometry {
namespace {

// A small valid layout; tests replace parts of it with bad values.
std::string ValidLayout(const std::string& obstacles = R"([{"rect": [160, 200, 80, 0.3]}])",
                        const std::string& hunters = "[[50, 55, 65], [150, 100, 100]]",
                        const std::string& extra = "") {
  return R"({"name": "t", "volume": {"min": [0, 0, 0], "max": [500, 500, 200]},
             "hunters": )" +
         hunters + R"(, "evader": {"start": [350, 55, 65], "goal": [100, 502, 175]},
             "obstacles": )" +
         obstacles + extra + "}";
}

TEST(LayoutTest, ParsesValidLayoutWithDefaults) {
  auto layout = ParseLayout(ValidLayout());
  ASSERT_TRUE(layout.ok()) << layout.status();
  EXPECT_EQ(layout->hunters.size(), 2u);
  EXPECT_FALSE(layout->hunters[0].heading_deg.has_value());
  EXPECT_DOUBLE_EQ(layout->evader.speed_kn, 4.0);
  EXPECT_DOUBLE_EQ(layout->evader.perception_m, 50.0);
  EXPECT_DOUBLE_EQ(layout->capture.radius_m, 40.0);
  EXPECT_DOUBLE_EQ(layout->capture.max_gap_deg, 120.0);
  EXPECT_EQ(layout->max_steps, 500);
  EXPECT_FALSE(layout->current.has_value());
}

TEST(LayoutTest, RectResolvesToPaperBox) {
  // Training W1 = W(160, 200, 80, 0.3) is 76.63 × 22.99 m
  // (docs/model.md#world-and-obstacles).
  const Box b = RectToBox(160, 200, 80, 0.3, Box{{0, 0, 0}, {500, 500, 200}});
  EXPECT_NEAR(b.Size().x(), 76.63, 0.005);
  EXPECT_NEAR(b.Size().y(), 22.99, 0.005);
  EXPECT_DOUBLE_EQ(b.Size().z(), 200.0);
  EXPECT_NEAR(b.Center().x(), 160.0, 1e-12);
  EXPECT_NEAR(b.Center().y(), 200.0, 1e-12);
}

TEST(LayoutTest, HunterObjectFormAndHeading) {
  auto layout = ParseLayout(
      ValidLayout("[]", R"([[50, 55, 65], {"pos": [400, 200, 90], "heading_deg": 180}])"));
  ASSERT_TRUE(layout.ok()) << layout.status();
  ASSERT_TRUE(layout->hunters[1].heading_deg.has_value());
  EXPECT_DOUBLE_EQ(*layout->hunters[1].heading_deg, 180.0);
  EXPECT_DOUBLE_EQ(layout->hunters[1].pos.z(), 90.0);
}

TEST(LayoutTest, RoundTripsThroughJson) {
  auto layout = ParseLayout(ValidLayout(
      R"([{"rect": [160, 200, 80, 0.3]}, {"box": {"min": [10, 10, 0], "max": [20, 30, 200]}}])",
      R"([[50, 55, 65], {"pos": [400, 200, 90], "heading_deg": 180}])",
      R"(, "current": {"speed": 0.5, "direction": [1, 1, 0], "period": 300, "preset": "shear"},
         "capture": {"radius_m": 30, "max_gap_deg": 150, "depth_margin_m": 5}, "max_steps": 321)"));
  ASSERT_TRUE(layout.ok()) << layout.status();
  const std::string json = LayoutToJson(*layout);
  auto again = ParseLayout(json);
  ASSERT_TRUE(again.ok()) << again.status() << "\n" << json;
  EXPECT_EQ(LayoutToJson(*again), json);
  EXPECT_TRUE(again->obstacles[0].from_rect);
  EXPECT_FALSE(again->obstacles[1].from_rect);
  EXPECT_EQ(again->current->preset, "shear");
  EXPECT_EQ(again->max_steps, 321);
  EXPECT_DOUBLE_EQ(again->capture.radius_m, 30.0);
}

struct BadLayoutCase {
  const char* what;
  std::string json;
  const char* expected_field;   // the message must start with this
  const char* expected_reason;  // and contain this
};

// Prints a case by its description in test names and failures.
void PrintTo(const BadLayoutCase& c, std::ostream* os) { *os << c.what; }

class BadLayoutTest : public ::testing::TestWithParam<BadLayoutCase> {};

TEST_P(BadLayoutTest, IsRejectedNamingTheField) {
  const BadLayoutCase& c = GetParam();
  auto layout = ParseLayout(c.json, LayoutLimits{.max_hunters = 8, .max_obstacles = 3});
  ASSERT_FALSE(layout.ok()) << c.what;
  EXPECT_EQ(layout.status().code(), absl::StatusCode::kInvalidArgument) << c.what;
  const std::string msg(layout.status().message());
  EXPECT_EQ(msg.rfind(c.expected_field, 0), 0u) << c.what << ": " << msg;
  EXPECT_NE(msg.find(c.expected_reason), std::string::npos) << c.what << ": " << msg;
}

const std::string kFourObstacles =
    R"([{"rect": [160, 200, 80, 0.3]}, {"rect": [100, 350, 50, 0.5]},
        {"rect": [300, 350, 50, 0.5]}, {"rect": [450, 275, 50, 0.5]}])";

INSTANTIATE_TEST_SUITE_P(
    Table, BadLayoutTest,
    ::testing::Values(
        BadLayoutCase{"truncated JSON", ValidLayout().substr(0, 60), "volume.max", "invalid JSON"},
        BadLayoutCase{"a syntax error in an obstacle",
                      ValidLayout(R"([{"rect": [160, 200, 80, 0.3]}, {"rect": [1, 2,, 3]}])"),
                      "obstacles[1].rect[2]", "invalid JSON"},
        BadLayoutCase{"a trailing comma after the last member",
                      ValidLayout("[]", "[[50, 55, 65]]", R"(, "max_steps": 500,)"), "(document)",
                      "invalid JSON at line 3, column 48: syntax error"},
        BadLayoutCase{"not an object", "[1, 2]", "(document)", "must be a JSON object"},
        BadLayoutCase{"unknown top-level key",
                      ValidLayout("[]", "[[50, 55, 65]]", R"(, "obstacels": [])"), "obstacels",
                      "unknown key"},
        BadLayoutCase{"unknown nested key",
                      ValidLayout(R"([{"rect": [160, 200, 80, 0.3], "color": "red"}])"),
                      "obstacles[0].color", "unknown key"},
        BadLayoutCase{"zero diagonal", ValidLayout(R"([{"rect": [160, 200, 0, 0.3]}])"),
                      "obstacles[0].rect[2]", "diagonal must be > 0"},
        BadLayoutCase{"negative aspect", ValidLayout(R"([{"rect": [160, 200, 80, -1]}])"),
                      "obstacles[0].rect[3]", "must be > 0"},
        BadLayoutCase{"rect wrong length", ValidLayout(R"([{"rect": [160, 200, 80]}])"),
                      "obstacles[0].rect", "4 numbers"},
        BadLayoutCase{"string instead of number",
                      ValidLayout(R"([{"rect": [160, "200", 80, 0.3]}])"), "obstacles[0].rect[1]",
                      "must be a number"},
        BadLayoutCase{"number overflow", ValidLayout(R"([{"rect": [1e999, 200, 80, 0.3]}])"),
                      "obstacles[0].rect[0]", "overflow"},
        BadLayoutCase{"a huge volume",
                      R"({"volume": {"min": [0, 0, 0], "max": [1e308, 500, 200]},
                          "hunters": [[1,1,1]], "evader": {"start": [2,2,2], "goal": [3,3,3]}})",
                      "volume.max[0]", "within ±10000 m"},
        BadLayoutCase{"a far evader goal",
                      R"({"hunters": [[1,1,1]], "evader": {"start": [2,2,2], "goal": [3,-2e4,3]}})",
                      "evader.goal[1]", "within ±10000 m"},
        BadLayoutCase{"a huge rect diagonal", ValidLayout(R"([{"rect": [160, 200, 1e12, 0.3]}])"),
                      "obstacles[0].rect[2]", "within ±10000 m"},
        BadLayoutCase{"box with zero size",
                      ValidLayout(R"([{"box": {"min": [10, 10, 0], "max": [10, 30, 200]}}])"),
                      "obstacles[0].box.max[0]", "size must be > 0"},
        BadLayoutCase{"obstacle outside the volume",
                      ValidLayout(R"([{"rect": [900, 200, 80, 0.3]}])"), "obstacles[0]",
                      "outside the volume"},
        BadLayoutCase{
            "rect and box together",
            ValidLayout(
                R"([{"rect": [160, 200, 80, 0.3], "box": {"min": [0,0,0], "max": [1,1,1]}}])"),
            "obstacles[0]", "exactly one"},
        BadLayoutCase{
            "inverted volume",
            R"({"volume": {"min": [0, 0, 200], "max": [500, 500, 0]}, "hunters": [[1,1,1]],
                          "evader": {"start": [2,2,2], "goal": [3,3,3]}})",
            "volume.max[2]", "inverted"},
        BadLayoutCase{"no hunters", ValidLayout("[]", "[]"), "hunters", "at least one"},
        BadLayoutCase{
            "too many hunters",
            ValidLayout(
                "[]", "[[1,1,1],[2,2,2],[3,3,3],[4,4,4],[5,5,5],[6,6,6],[7,7,7],[8,8,8],[9,9,9]]"),
            "hunters", "exceed the limit of 8"},
        BadLayoutCase{"too many obstacles", ValidLayout(kFourObstacles), "obstacles",
                      "exceed the limit of 3"},
        BadLayoutCase{"hunter as a string", ValidLayout("[]", R"(["here"])"), "hunters[0]",
                      "must be [x, y, z]"},
        BadLayoutCase{"hunter with 2 numbers", ValidLayout("[]", "[[1, 2]]"), "hunters[0]",
                      "3 numbers"},
        BadLayoutCase{"hunter outside", ValidLayout("[]", "[[50, 55, 65], [600, 55, 65]]"),
                      "hunters[1]", "outside the volume"},
        BadLayoutCase{"two hunters on one start",
                      ValidLayout("[]", "[[50, 55, 65], [150, 100, 100], [50, 55, 65]]"),
                      "hunters[2]",
                      "is 0.00 m from hunters[0]'s; starts must be at least 4 m apart"},
        BadLayoutCase{"two hunters 3 m apart", ValidLayout("[]", "[[50, 55, 65], [53, 55, 65]]"),
                      "hunters[1]", "is 3.00 m from hunters[0]'s"},
        BadLayoutCase{"hunter inside an obstacle",
                      ValidLayout(R"([{"rect": [160, 200, 80, 0.3]}])", "[[160, 205, 50]]"),
                      "hunters[0]", "inside obstacles[0]"},
        BadLayoutCase{"hunter inside the inflated obstacle",
                      ValidLayout(R"([{"rect": [160, 200, 80, 0.3]}])", "[[160, 212.5, 50]]"),
                      "hunters[0]", "inside obstacles[0]"},
        BadLayoutCase{"evader missing", R"({"hunters": [[1, 1, 1]]})", "evader", "missing"},
        BadLayoutCase{
            "evader start inside obstacle",
            R"({"hunters": [[1, 1, 1]], "evader": {"start": [160, 200, 50], "goal": [1, 502, 1]},
                          "obstacles": [{"rect": [160, 200, 80, 0.3]}]})",
            "evader.start", "inside obstacles[0]"},
        BadLayoutCase{
            "evader zero speed",
            R"({"hunters": [[1, 1, 1]], "evader": {"start": [5, 5, 5], "goal": [1, 502, 1], "speed_kn": 0}})",
            "evader.speed_kn", "> 0"},
        BadLayoutCase{"unknown current preset",
                      ValidLayout("[]", "[[50, 55, 65]]",
                                  R"(, "current": {"speed": 0.5, "preset": "storm"})"),
                      "current.preset", "unknown preset"},
        BadLayoutCase{
            "zero current direction",
            ValidLayout("[]", "[[50, 55, 65]]", R"(, "current": {"direction": [0, 0, 0]})"),
            "current.direction", "non-zero"},
        BadLayoutCase{"negative capture radius",
                      ValidLayout("[]", "[[50, 55, 65]]", R"(, "capture": {"radius_m": -1})"),
                      "capture.radius_m", "> 0"},
        BadLayoutCase{"max_steps not integer",
                      ValidLayout("[]", "[[50, 55, 65]]", R"(, "max_steps": 1.5)"), "max_steps",
                      "integer"},
        BadLayoutCase{"max_steps zero", ValidLayout("[]", "[[50, 55, 65]]", R"(, "max_steps": 0)"),
                      "max_steps", "must be in"}),
    [](const ::testing::TestParamInfo<BadLayoutCase>& info) {
      std::string name = info.param.what;
      for (char& ch : name) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return name;
    });

// The layout reader opens only regular files within its size limit: a FIFO
// does not block it, a device does not feed it without end, and a file over
// the limit is refused before a byte is read.
// A syntax error deep in a very large layout is named once, by its field and
// its line and column; the text is parsed in one pass (json::sax_parse), so
// a 200 000-obstacle request costs what its size does (BENCHMARKS.md, "Layout
// parsing"), not its size squared.
TEST(LayoutTest, ASyntaxErrorInAHugeLayoutNamesItsFieldLineAndColumn) {
  std::string obstacles = "[\n";
  for (int i = 0; i < 200000; ++i) {
    absl::StrAppend(&obstacles, R"({"rect": [160, 200, 80, 0.3]},)", "\n");
  }
  obstacles += "]";  // a trailing comma before it
  auto layout = ParseLayout(ValidLayout(obstacles));
  ASSERT_FALSE(layout.ok());
  const std::string msg(layout.status().message());
  EXPECT_EQ(msg.rfind("obstacles[200000]: invalid JSON at line 200004, column 1: syntax error", 0),
            0u)
      << msg.substr(0, 300);
  EXPECT_EQ(msg.find("json.exception"), std::string::npos) << "no parser internals: " << msg;
  EXPECT_LT(msg.size(), 400u);  // named once, not echoed
  // The same obstacles without the comma parse and are refused by their number.
  obstacles.erase(obstacles.size() - 3, 1);
  auto many = ParseLayout(ValidLayout(obstacles));
  ASSERT_FALSE(many.ok());
  EXPECT_NE(many.status().message().find("200000 obstacles exceed the limit of 4096"),
            std::string::npos)
      << many.status();
}

TEST(LayoutTest, ALayoutNameIsAtMost128Characters) {
  std::string layout = ValidLayout();
  const std::string at_limit = std::string(128, 'n');
  layout.replace(layout.find(R"("name": "t")"), 11, R"("name": ")" + at_limit + "\"");
  EXPECT_TRUE(ParseLayout(layout).ok());
  layout.replace(layout.find(at_limit), 128, std::string(129, 'n'));
  auto refused = ParseLayout(layout);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(std::string(refused.status().message()).rfind("name: at most 128 characters", 0), 0u)
      << refused.status();
}

TEST(LayoutTest, LoadLayoutFileReadsOnlyRegularFilesWithinTheLimit) {
  auto code_and_message = [](const std::string& path, const LayoutLimits& limits = {}) {
    auto layout = LoadLayoutFile(path, limits);
    EXPECT_FALSE(layout.ok()) << path;
    return std::make_pair(layout.status().code(), std::string(layout.status().message()));
  };
  auto [device, device_message] = code_and_message("/dev/zero");
  EXPECT_EQ(device, absl::StatusCode::kInvalidArgument);
  EXPECT_NE(device_message.find("not a regular file"), std::string::npos) << device_message;

  const std::string fifo = ::testing::TempDir() + "/layout_fifo";
  std::remove(fifo.c_str());
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  auto [pipe, pipe_message] = code_and_message(fifo);
  EXPECT_EQ(pipe, absl::StatusCode::kInvalidArgument);
  EXPECT_NE(pipe_message.find("FIFO"), std::string::npos) << pipe_message;
  std::remove(fifo.c_str());

  auto [folder, folder_message] = code_and_message(::testing::TempDir());
  EXPECT_EQ(folder, absl::StatusCode::kInvalidArgument);
  EXPECT_NE(folder_message.find("is a directory"), std::string::npos) << folder_message;
  EXPECT_EQ(code_and_message(::testing::TempDir() + "/no-such.json").first,
            absl::StatusCode::kNotFound);

  // A valid layout file one byte over the limit is refused, at the limit read.
  const std::string file = ::testing::TempDir() + "/layout_limit.json";
  const std::string text = ValidLayout();
  std::ofstream(file) << text;
  LayoutLimits tight;
  tight.max_file_bytes = text.size() - 1;
  auto [big, big_message] = code_and_message(file, tight);
  EXPECT_EQ(big, absl::StatusCode::kResourceExhausted);
  EXPECT_NE(big_message.find("over the limit"), std::string::npos) << big_message;
  tight.max_file_bytes = text.size();
  EXPECT_TRUE(LoadLayoutFile(file, tight).ok());
  // The default limit (64 MB) holds for a sparse file that takes no space.
  std::filesystem::resize_file(file, (64ull << 20) + 1);
  EXPECT_EQ(code_and_message(file).first, absl::StatusCode::kResourceExhausted);
  std::remove(file.c_str());
}

}  // namespace
}  // namespace auvhunt::geometry
