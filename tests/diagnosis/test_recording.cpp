// The recording reader: units converted to the diagnosis's (%, kN, mm, rad), repeats
// split by their id, and every kind of bad file rejected with a message that names the
// column or row and what is allowed.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "diagnosis/recording.hpp"

using namespace bg::diagnosis;

namespace {
std::string write(const std::string& name, const std::string& text) {
  const std::string p = ::testing::TempDir() + "/bg_rec_" + name + ".csv";
  std::ofstream(p) << text;
  return p;
}
const RecordingSchema kTension{"strain", {"force"}, "", 1.0};
const RecordingSchema kPullout{"displacement", {"force", "porosity", "strain A"}, "", 1.0};

std::string error_of(const std::string& file, const RecordingSchema& s) {
  try {
    read_recording(file, s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Recording, UnitsAndRepeats) {
  const std::string f = write("ok",
                              "repeat [-],strain [%],force [kN]\n"
                              "1,1,0.1\n1,2,0.2\n1,3,0.3\n1,4,0.4\n1,5,0.5\n"
                              "2,1.5,0.11\n2,2.5,0.21\n2,3.5,0.31\n2,4.5,0.41\n2,5.5,\n");
  const Recording r = read_recording(f, kTension);
  ASSERT_EQ(r.repeats.size(), 2u);
  ASSERT_EQ(r.channels.size(), 1u);
  EXPECT_DOUBLE_EQ(r.repeats[0].x[2], 0.03);
  EXPECT_DOUBLE_EQ(r.repeats[0].y.at("force")[2], 300.0);
  EXPECT_DOUBLE_EQ(r.repeats[1].x[0], 0.015);
  EXPECT_TRUE(std::isnan(r.repeats[1].y.at("force")[4]));  // an empty cell: missing

  const std::string g = write("pull", "displacement [mm],force [kN],porosity [-],strain A [%]\n"
                                      "0,0,0.4,0\n1,0.5,0.41,0.1\n2,0.8,0.42,0.2\n3,1,0.43,0.3\n4,1.1,0.44,0.4\n");
  const Recording p = read_recording(g, kPullout);
  EXPECT_DOUBLE_EQ(p.repeats[0].x[3], 3e-3);
  EXPECT_DOUBLE_EQ(p.repeats[0].y.at("strain A")[1], 1e-3);
  EXPECT_EQ(p.channels.size(), 3u);
}

TEST(Recording, ExtensionAsTheControlOfATensionTest) {
  // a rib of 50 mm: 1 mm of grip travel is 2 % strain
  const RecordingSchema s{"strain", {"force"}, "extension", 1.0 / 0.05};
  const std::string f = write("ext", "extension [mm],force [N]\n0,0\n1,100\n2,200\n3,300\n4,400\n");
  const Recording r = read_recording(f, s);
  EXPECT_EQ(r.control, "strain");
  EXPECT_NEAR(r.repeats[0].x[3], 0.06, 1e-15);
  const std::string both = write("both", "extension [mm],strain [%],force [N]\n0,0,0\n1,2,1\n2,4,2\n3,6,3\n4,8,4\n");
  EXPECT_NE(error_of(both, s).find("two control columns"), std::string::npos);
}

TEST(Recording, BadFilesNameWhatIsWrong) {
  EXPECT_NE(error_of(write("unknown", "strain [-],torque [N]\n0,1\n"), kTension).find("unknown column 'torque'"),
            std::string::npos);
  EXPECT_NE(error_of(write("unknown2", "strain [-],torque [N]\n0,1\n"), kTension).find("'force'"), std::string::npos);
  const std::string unit = error_of(write("unit", "strain [-],force [kg]\n0,1\n"), kTension);
  EXPECT_NE(unit.find("[kg]"), std::string::npos) << unit;
  EXPECT_NE(unit.find("N, kN"), std::string::npos) << unit;
  EXPECT_NE(error_of(write("nounit", "strain,force [N]\n0,1\n"), kTension).find("no unit"), std::string::npos);
  const std::string mono = error_of(write("mono", "strain [-],force [N]\n0,0\n0.1,1\n0.2,2\n0.15,3\n0.3,4\n0.4,5\n"),
                                    kTension);
  EXPECT_NE(mono.find("row 5"), std::string::npos) << mono;
  EXPECT_NE(mono.find("does not increase"), std::string::npos) << mono;
  const std::string nan = error_of(write("nan", "strain [-],force [N]\n0,0\n0.1,abc\n"), kTension);
  EXPECT_NE(nan.find("'abc' is not a number"), std::string::npos) << nan;
  EXPECT_NE(nan.find("row 3"), std::string::npos) << nan;
  EXPECT_NE(error_of(write("short", "strain [-],force [N]\n0,0\n0.1,1\n"), kTension).find("at least 5"),
            std::string::npos);
  EXPECT_NE(error_of(write("nocontrol", "force [N]\n0\n1\n2\n3\n4\n"), kTension).find("no 'strain' column"),
            std::string::npos);
  EXPECT_NE(error_of(::testing::TempDir() + "/bg_rec_missing.csv", kTension).find("cannot be opened"),
            std::string::npos);
}

TEST(Recording, WrittenFileReadsBack) {
  Recording r;
  r.control = "strain";
  r.channels = {"force"};
  for (int k = 0; k < 2; ++k) {
    Repeat rep;
    for (int i = 0; i < 6; ++i) {
      rep.x.push_back(0.01 * i + 0.001 * k);
      rep.y["force"].push_back(100.0 * i + k);
    }
    r.repeats.push_back(rep);
  }
  const std::string p = ::testing::TempDir() + "/bg_rec_written.csv";
  write_recording(p, r);
  const Recording q = read_recording(p, kTension);
  ASSERT_EQ(q.repeats.size(), 2u);
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 6; ++i) {
      EXPECT_DOUBLE_EQ(q.repeats[k].x[i], r.repeats[k].x[i]);
      EXPECT_DOUBLE_EQ(q.repeats[k].y.at("force")[i], r.repeats[k].y.at("force")[i]);
    }
  EXPECT_FALSE(std::filesystem::exists(p + ".part"));
}
