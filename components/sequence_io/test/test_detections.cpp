#include <catch2/catch.hpp>

#include "test_support.hpp"
#include "tipflow/sequence_io/detections.hpp"

using namespace tipflow::sequence_io;
using namespace tipflow::sequence_io::test;
using Catch::Matchers::Contains;

namespace {

std::vector<FrameDetections> read_csv(const TempDir& dir, const std::string& text,
                                      std::size_t n_frames = 10) {
  const auto file = dir.path() / "detections.csv";
  write_text(file, text);
  return read_detections(file, n_frames);
}

// Expects reading `text` to fail at `line` with a message containing `what`.
void expect_csv_error(const std::string& text, int line, const std::string& what,
                      std::size_t n_frames = 10) {
  TempDir dir;
  try {
    read_csv(dir, text, n_frames);
    FAIL("read_detections accepted a malformed file");
  } catch (const SequenceError& e) {
    INFO(e.what());
    CHECK_THAT(e.what(), Contains((dir.path() / "detections.csv").string() + ":" +
                                  std::to_string(line) + ": "));
    CHECK_THAT(e.what(), Contains(what));
    CHECK(e.where().line == line);
  }
}

const std::string kHeader = "frame,u,v,scale_px,score\n";

}  // namespace

TEST_CASE("detections: the spec example groups adjacent rows best first", "[detections]") {
  TempDir dir;
  const auto groups = read_csv(dir, kHeader + "0,312.5,201.0,9.4,153.2\n1,318.0,199.5,9.1,149.0\n"
                                              "1,122.0,310.0,4.2,80.5\n");
  REQUIRE(groups.size() == 2);
  CHECK(groups[0].frame == 0);
  CHECK(groups[0].best().u == 312.5);
  REQUIRE(groups[1].candidates.size() == 2);
  CHECK(groups[1].best().score == 149.0);
  CHECK(groups[1].candidates[1].u == 122.0);
  CHECK(groups[1].candidates[1].scale_px == 4.2);
}

TEST_CASE("detections: CRLF, no final newline, empty scale, extra columns, any frame order",
          "[detections]") {
  TempDir dir;
  const auto groups = read_csv(dir, "frame,u,v,scale_px,score,note\r\n3,1.5,2.5,,7,a\r\n0,4,5,1,8,b");
  REQUIRE(groups.size() == 2);
  CHECK(groups[0].frame == 0);
  CHECK(groups[1].frame == 3);
  CHECK_FALSE(groups[1].best().scale_px.has_value());
  CHECK(groups[0].best().score == 8.0);
  CHECK(read_csv(dir, kHeader).empty());
  const auto bom = read_csv(dir, "\xEF\xBB\xBF" + kHeader + "\n1, 2.5 ,3,,4\n\n");
  REQUIRE(bom.size() == 1);
  CHECK(bom[0].best().u == 2.5);
}

TEST_CASE("detections: write then read is bit-exact", "[detections]") {
  TempDir dir;
  std::vector<FrameDetections> written{
      {2, {{2, 0.1, 1.0 / 3.0, std::nullopt, -5e-300}, {2, 319.5, 239.49999999999997, 9.25, 1e12}}},
      {0, {{0, -0.0, 7.0, 0.0, 3.0}}}};
  const auto file = dir.path() / "out.csv";
  write_detections(file, written);
  CHECK_THAT(read_text(file), Contains("frame,u,v,scale_px,score\n2,0.1,") && Contains(",,-5.0e-300\n"));
  const auto got = read_detections(file, 3);
  REQUIRE(got.size() == 2);
  CHECK(got[0].frame == 0);
  CHECK(std::signbit(got[0].best().u));
  CHECK(got[0].best().scale_px == 0.0);
  REQUIRE(got[1].candidates.size() == 2);
  CHECK(got[1].candidates[0].v == 1.0 / 3.0);
  CHECK_FALSE(got[1].candidates[0].scale_px.has_value());
  CHECK(got[1].candidates[0].score == -5e-300);
  CHECK(got[1].candidates[1].v == 239.49999999999997);
}

TEST_CASE("detections: writer refuses invalid groups", "[detections]") {
  TempDir dir;
  const auto file = dir.path() / "out.csv";
  CHECK_THROWS_WITH(write_detections(file, {{1, {}}}), Contains("no candidates"));
  CHECK_THROWS_WITH(write_detections(file, {{1, {{1, 0, 0, {}, 1}}}, {1, {{1, 0, 0, {}, 1}}}}),
                    Contains("twice"));
  CHECK_THROWS_WITH(write_detections(file, {{1, {{1, std::nan(""), 0, {}, 1}}}}), Contains("'u'"));
  CHECK_THROWS_WITH(write_detections(file, {{-1, {{-1, 0, 0, {}, 1}}}}), Contains("negative"));
  CHECK_FALSE(std::filesystem::exists(file));
}

TEST_CASE("detections: every malformed file names its line", "[detections]") {
  expect_csv_error("", 1, "missing header");
  expect_csv_error("0,1,2,3,4\n", 1, "header must start with");
  expect_csv_error("frame,u,v,score\n0,1,2,3\n", 1, "column 4 is 'score'");
  expect_csv_error("frame,v,u,scale_px,score\n", 1, "column 2 is 'v'");
  expect_csv_error(kHeader + "0,1,2,3,4\n1,1,2,3\n", 3, "has 4 fields, the header has 5");
  expect_csv_error(kHeader + "0,1,2,3,4,5\n", 2, "has 6 fields");
  expect_csv_error(kHeader + "0,1,abc,3,4\n", 2, "column 'v': not a number: 'abc'");
  expect_csv_error(kHeader + "x,1,2,3,4\n", 2, "column 'frame': not an integer");
  expect_csv_error(kHeader + "1.5,1,2,3,4\n", 2, "not an integer");
  expect_csv_error(kHeader + "-1,1,2,3,4\n", 2, "negative frame index");
  expect_csv_error(kHeader + "0,1,2,3,4\n10,1,2,3,4\n", 3, "out of range, the sequence has 10");
  expect_csv_error(kHeader + "1,1,2,3,4\n2,1,2,3,4\n1,1,2,3,4\n", 4, "first row is on line 2");
  expect_csv_error(kHeader + "0,nan,2,3,4\n", 2, "column 'u': not a finite number");
  expect_csv_error(kHeader + "0,1,2,inf,4\n", 2, "column 'scale_px': not a finite");
  expect_csv_error(kHeader + "0,1,2,3,-inf\r\n", 2, "column 'score': not a finite");
  expect_csv_error(kHeader + "0,,2,3,4\n", 2, "column 'u': is empty");
  expect_csv_error(kHeader + "0,1,2,-3,4\n", 2, "column 'scale_px'");
  CHECK_THROWS_AS(read_detections("/nonexistent/detections.csv", 3), SequenceError);
}
