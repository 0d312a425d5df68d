// The §2 datagrams (interfaces.md): POSE decoding with every drop reason, TRACK encoding byte for
// byte and its exact round trip, and the handshake messages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "fieldtrack/protocol/messages.hpp"

namespace fieldtrack::daemon {
namespace {

constexpr const char* kGoodPose =
    R"({"class": "POSE", "target": "A1", "seq": 1234, "t_ns": 1765620000123456789,
        "position_m": [0.12, -0.40, 812.5], "orientation_wxyz": [1.0, 0.0, 0.0, 0.0]})";

TEST(DecodePose, ReadsTheExampleOfInterfacesMd) {
  const auto pose = decode_pose(kGoodPose);
  ASSERT_TRUE(pose) << pose.error().detail;
  const auto& p = pose.value();
  EXPECT_EQ(p.target, "A1");
  EXPECT_EQ(p.seq, 1234u);
  EXPECT_EQ(p.t_ns, 1765620000123456789);  // exact: a double would round it to ...456768
  EXPECT_EQ(p.position_m[0], 0.12);
  EXPECT_EQ(p.position_m[1], -0.40);
  EXPECT_EQ(p.position_m[2], 812.5);
  ASSERT_TRUE(p.orientation_wxyz.has_value());
  EXPECT_EQ(*p.orientation_wxyz, (std::array<double, 4>{1.0, 0.0, 0.0, 0.0}));
}

struct GoodCase {
  const char* what;
  const char* datagram;
  std::uint64_t seq;
  std::int64_t t_ns;
  bool has_orientation;
  std::array<double, 4> orientation;
};

TEST(DecodePose, AcceptsVariants) {
  const GoodCase cases[] = {
      {"orientation is optional",
       R"({"class":"POSE","target":"x","seq":0,"t_ns":0,"position_m":[0,0,0]})",
       0,
       0,
       false,
       {}},
      {"orientation is normalised",
       R"({"class":"POSE","target":"x","seq":1,"t_ns":-5,"position_m":[1,2,3],"orientation_wxyz":[2,0,0,0]})",
       1,
       -5,
       true,
       {1, 0, 0, 0}},
      {"a non-unit quaternion keeps its direction",
       R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[1,2,3],"orientation_wxyz":[0,3,0,4]})",
       1,
       1,
       true,
       {0, 0.6, 0, 0.8}},
      {"seq up to 2^64-1, t_ns to 2^63-1",
       R"({"class":"POSE","target":"x","seq":18446744073709551615,"t_ns":9223372036854775807,"position_m":[0,0,0]})",
       std::numeric_limits<std::uint64_t>::max(),
       std::numeric_limits<std::int64_t>::max(),
       false,
       {}},
      {"t_ns down to -2^63",
       R"({"class":"POSE","target":"x","seq":1,"t_ns":-9223372036854775808,"position_m":[0,0,0]})",
       1,
       std::numeric_limits<std::int64_t>::min(),
       false,
       {}},
      {"unknown members are ignored, however nested",
       R"({"junk":{"a":[1,{"b":[[],{}]}],"c":null},"class":"POSE","more":[1e5,"x",true],"target":"x",
           "seq":7,"t_ns":8,"position_m":[0,0,0],"z":"POSE"})",
       7,
       8,
       false,
       {}},
      {"members in any order, class last",
       R"({"position_m":[0,0,0],"t_ns":3,"seq":2,"target":"x","class":"POSE"})",
       2,
       3,
       false,
       {}},
      {"whitespace around",
       " \n\t{\"class\":\"POSE\",\"target\":\"x\",\"seq\":1,\"t_ns\":1,\"position_m\":[0,0,0]}\n ",
       1,
       1,
       false,
       {}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const auto pose = decode_pose(c.datagram);
    ASSERT_TRUE(pose) << pose.error().detail;
    EXPECT_EQ(pose.value().seq, c.seq);
    EXPECT_EQ(pose.value().t_ns, c.t_ns);
    ASSERT_EQ(pose.value().orientation_wxyz.has_value(), c.has_orientation);
    if (c.has_orientation) {
      for (std::size_t i = 0; i < 4; ++i)
        EXPECT_NEAR((*pose.value().orientation_wxyz)[i], c.orientation[i], 1e-15);
    }
  }
}

struct BadCase {
  const char* datagram;
  DropReason reason;
  const char* detail;  // must appear in the detail line
};

std::string long_target() {
  return R"({"class":"POSE","target":")" + std::string(65, 'a') +
         R"(","seq":1,"t_ns":1,"position_m":[0,0,0]})";
}

TEST(DecodePose, DropsEveryKindOfBadDatagramWithItsReason) {
  const std::string too_long = long_target();
  const BadCase cases[] = {
      // not JSON
      {"", DropReason::not_json, "empty"},
      {"POSE A1 1 2 3", DropReason::not_json, "not valid JSON"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0]} {})", DropReason::not_json,
       "not valid JSON"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0])", DropReason::not_json,
       "not valid JSON"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[NaN,0,0]})", DropReason::not_json,
       "not valid JSON"},
      {"{\"class\":\"POSE\",\"target\":\"\xff\",\"seq\":1,\"t_ns\":1,\"position_m\":[0,0,0]}",
       DropReason::not_json, "not valid JSON"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0],})", DropReason::not_json,
       "not valid JSON"},
      // Text that starts like a JSON scalar or array but is not JSON at all is not_json, not
      // not_object: the reason is "valid JSON but not an object" only for valid JSON.
      {R"("point": "P1", "seconds": 10})", DropReason::not_json, "not valid JSON"},
      {R"("POSE" {"target":"x"})", DropReason::not_json, "not valid JSON"},
      {"42 43", DropReason::not_json, "not valid JSON"},
      {"[1,2", DropReason::not_json, "not valid JSON"},
      {R"([{"class":"POSE"}, )", DropReason::not_json, "not valid JSON"},
      // not an object
      {"[1,2,3]", DropReason::not_object, "expected an object"},
      {R"([{"class":"POSE"}, [], "x"])", DropReason::not_object, "expected an object, got array"},
      {"\"POSE\"", DropReason::not_object, "expected an object"},
      {"42", DropReason::not_object, "expected an object"},
      {"null", DropReason::not_object, "expected an object"},
      // class
      {R"({"target":"x","seq":1,"t_ns":1,"position_m":[0,0,0]})", DropReason::missing_field,
       "class: missing"},
      {R"({"class":7,"target":"x","seq":1,"t_ns":1,"position_m":[0,0,0]})", DropReason::wrong_type,
       "class: expected a string, got number"},
      {R"({"class":"TRACK","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0]})", DropReason::wrong_class,
       R"(class: expected "POSE", got "TRACK")"},
      {R"({"class":"pose","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0]})", DropReason::wrong_class,
       "class: expected"},
      {R"({"class":"WATCH","enable":true})", DropReason::wrong_class, "class: expected"},
      // missing members
      {R"({"class":"POSE","seq":1,"t_ns":1,"position_m":[0,0,0]})", DropReason::missing_field,
       "target: missing"},
      {R"({"class":"POSE","target":"x","t_ns":1,"position_m":[0,0,0]})", DropReason::missing_field,
       "seq: missing"},
      {R"({"class":"POSE","target":"x","seq":1,"position_m":[0,0,0]})", DropReason::missing_field,
       "t_ns: missing"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1})", DropReason::missing_field, "position_m: missing"},
      // wrong types
      {R"({"class":"POSE","target":1,"seq":1,"t_ns":1,"position_m":[0,0,0]})", DropReason::wrong_type,
       "target: expected a string, got number"},
      {R"({"class":"POSE","target":"x","seq":"1","t_ns":1,"position_m":[0,0,0]})", DropReason::wrong_type,
       "seq: expected an unsigned 64-bit integer, got string"},
      {R"({"class":"POSE","target":"x","seq":1.0,"t_ns":1,"position_m":[0,0,0]})", DropReason::wrong_type,
       "seq: expected an unsigned 64-bit integer, got 1.0"},
      {R"({"class":"POSE","target":"x","seq":1e3,"t_ns":1,"position_m":[0,0,0]})", DropReason::wrong_type,
       "seq:"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1.5,"position_m":[0,0,0]})", DropReason::wrong_type,
       "t_ns:"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":true,"position_m":[0,0,0]})", DropReason::wrong_type,
       "t_ns: expected a signed 64-bit integer, got boolean"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":{"x":0,"y":0,"z":0}})",
       DropReason::wrong_type, "position_m: expected an array of numbers, got object"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":5})", DropReason::wrong_type,
       "position_m: expected an array of numbers, got number"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,"1",0]})", DropReason::wrong_type,
       "position_m[1]: expected a number, got string"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0,"NaN"]})", DropReason::wrong_type,
       "position_m[2]: expected a number, got string"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[null,0,0]})", DropReason::wrong_type,
       "position_m[0]: expected a number, got null"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,[0],0]})", DropReason::wrong_type,
       "position_m[1]: expected a number, got array"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0],"orientation_wxyz":null})",
       DropReason::wrong_type, "orientation_wxyz: expected an array of numbers, got null"},
      // not finite
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,1e999,0]})", DropReason::non_finite,
       "position_m[1]"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0],"orientation_wxyz":[-1e400,0,0,0]})",
       DropReason::non_finite, "orientation_wxyz[0]"},
      // bad values
      {R"({"class":"POSE","target":"","seq":1,"t_ns":1,"position_m":[0,0,0]})", DropReason::bad_value,
       "target: must not be empty"},
      {too_long.c_str(), DropReason::bad_value, "target: longer than 64 bytes"},
      {R"({"class":"POSE","target":"x","seq":-1,"t_ns":1,"position_m":[0,0,0]})", DropReason::bad_value,
       "seq: expected an unsigned 64-bit integer, got -1"},
      // -0 is refused like any negative integer, and the message shows what was sent.
      {R"({"class":"POSE","target":"x","seq":-0,"t_ns":1,"position_m":[0,0,0]})", DropReason::bad_value,
       "seq: expected an unsigned 64-bit integer, got -0"},
      {R"({"class":"POSE","target":"x","seq":18446744073709551616,"t_ns":1,"position_m":[0,0,0]})",
       DropReason::wrong_type, "seq:"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":9223372036854775808,"position_m":[0,0,0]})",
       DropReason::bad_value, "t_ns: expected a signed 64-bit integer, got 9223372036854775808"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0]})", DropReason::bad_value,
       "position_m: expected 3 numbers, got 2"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0,0]})", DropReason::bad_value,
       "position_m: expected 3 numbers, got 4"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0],"orientation_wxyz":[0,0,0,0]})",
       DropReason::bad_value, "orientation_wxyz: quaternion norm"},
      {R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0],"orientation_wxyz":[1,0,0]})",
       DropReason::bad_value, "orientation_wxyz: expected 4 numbers, got 3"},
      {R"({"class":"POSE","target":"x","seq":1,"seq":2,"t_ns":1,"position_m":[0,0,0]})",
       DropReason::bad_value, "seq: appears twice"},
      {R"({"class":"POSE","class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0]})",
       DropReason::bad_value, "class: appears twice"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.datagram);
    const auto pose = decode_pose(c.datagram);
    ASSERT_FALSE(pose);
    EXPECT_EQ(drop_reason_name(pose.error().reason), drop_reason_name(c.reason));
    EXPECT_NE(pose.error().detail.find(c.detail), std::string::npos) << pose.error().detail;
  }
}

TEST(DecodePose, ReasonsFollowTheirPriority) {
  // Not JSON wins over a bad member seen before the syntax error.
  EXPECT_EQ(decode_pose(R"({"class":"POSE","seq":"x", )").error().reason, DropReason::not_json);
  // The class wins over bad members: a datagram of another class is not a broken POSE.
  EXPECT_EQ(decode_pose(R"({"seq":"x","class":"NOPE"})").error().reason, DropReason::wrong_class);
  // The first bad member in document order wins over later ones and over missing members.
  const auto e = decode_pose(R"({"class":"POSE","t_ns":"a","seq":"b"})").error();
  EXPECT_EQ(e.reason, DropReason::wrong_type);
  EXPECT_EQ(e.detail.rfind("t_ns:", 0), 0u) << e.detail;
}

TEST(DecodePose, DeepNestingInAnUnknownMemberIsSkippedWithoutRecursion) {
  const std::string deep = R"({"class":"POSE","target":"x","seq":1,"t_ns":1,"position_m":[0,0,0],"junk":)" +
                           std::string(4000, '[') + std::string(4000, ']') + "}";
  EXPECT_TRUE(decode_pose(deep));
}

TrackMessage example_track() {
  TrackMessage t;
  t.target = "A1";
  t.seq = 99;
  t.source_seq = 1234;
  t.t_ns = 1765620000123456789;
  t.position_m = {12.3, 845.1, 41.7};
  t.orientation_wxyz = std::array<double, 4>{0.99, 0.0, 0.01, 0.1};
  t.azimuth_deg = -3.51;
  t.elevation_deg = 2.94;
  t.encoder_age_ms = 1.2;
  t.calibration = "cal-2026-12-13T10:00:00Z";
  t.status = TrackStatus::ok;
  return t;
}

TEST(EncodeTrack, WritesTheMembersOfInterfacesMdInOrder) {
  const auto datagram = encode_track(example_track());
  ASSERT_TRUE(datagram) << datagram.error().detail;
  EXPECT_EQ(
      datagram.value(),
      R"({"class":"TRACK","target":"A1","seq":99,"source_seq":1234,"t_ns":1765620000123456789,)"
      R"("position_m":[12.3,845.1,41.7],"orientation_wxyz":[0.99,0.0,0.01,0.1],"azimuth_deg":-3.51,)"
      R"("elevation_deg":2.94,"encoder_age_ms":1.2,"calibration":"cal-2026-12-13T10:00:00Z","status":"ok"})");
  // And it is valid JSON to a general-purpose parser.
  const auto parsed = nlohmann::json::parse(datagram.value());
  EXPECT_EQ(parsed["t_ns"].get<std::int64_t>(), 1765620000123456789);
  EXPECT_EQ(parsed["status"], "ok");
}

TEST(EncodeTrack, OmitsOrientationWhenThePoseHadNone) {
  auto track = example_track();
  track.orientation_wxyz.reset();
  const auto datagram = encode_track(track);
  ASSERT_TRUE(datagram);
  EXPECT_EQ(datagram.value().find("orientation_wxyz"), std::string::npos);
  const auto back = decode_track(datagram.value());
  ASSERT_TRUE(back) << back.error().detail;
  EXPECT_FALSE(back.value().orientation_wxyz.has_value());
}

std::uint64_t bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

TEST(EncodeTrack, RoundTripsEveryDoubleBitForBit) {
  const double hard[] = {0.1 + 0.2,
                         -0.0,
                         5e-324,
                         1.7976931348623157e308,
                         123456789.123456789,
                         1e21,
                         1e-7,
                         -2.2250738585072014e-308,
                         3.0,
                         6.02214076e23};
  std::uint64_t seq = 0;
  for (const double v : hard) {
    SCOPED_TRACE(v);
    TrackMessage t = example_track();
    t.seq = seq++;
    t.position_m = {v, -v, v / 3};
    t.orientation_wxyz = std::array<double, 4>{v, 1.0 / 3.0, 0.0, -1.0};
    t.azimuth_deg = v;
    t.elevation_deg = -v;
    t.encoder_age_ms = v / 7;
    t.status = TrackStatus::extrapolated;
    const auto datagram = encode_track(t);
    ASSERT_TRUE(datagram) << datagram.error().detail;
    const auto back = decode_track(datagram.value());
    ASSERT_TRUE(back) << back.error().detail << "\n" << datagram.value();
    const auto& b = back.value();
    EXPECT_EQ(b.seq, t.seq);
    EXPECT_EQ(b.source_seq, t.source_seq);
    EXPECT_EQ(b.t_ns, t.t_ns);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(bits(b.position_m[i]), bits(t.position_m[i]));
    for (std::size_t i = 0; i < 4; ++i)
      EXPECT_EQ(bits((*b.orientation_wxyz)[i]), bits((*t.orientation_wxyz)[i]));
    EXPECT_EQ(bits(b.azimuth_deg), bits(t.azimuth_deg));
    EXPECT_EQ(bits(b.elevation_deg), bits(t.elevation_deg));
    EXPECT_EQ(bits(b.encoder_age_ms), bits(t.encoder_age_ms));
    EXPECT_EQ(b.calibration, t.calibration);
    EXPECT_EQ(b.status, TrackStatus::extrapolated);
  }
}

TEST(EncodeTrack, EscapesStrings) {
  auto t = example_track();
  t.target = "a\"b\\c\n\x01é";
  t.calibration = "";
  const auto datagram = encode_track(t);
  ASSERT_TRUE(datagram);
  EXPECT_NE(datagram.value().find(R"("target":"a\"b\\c\u000a\u0001é")"), std::string::npos)
      << datagram.value();
  const auto back = decode_track(datagram.value());
  ASSERT_TRUE(back) << back.error().detail;
  EXPECT_EQ(back.value().target, t.target);
  EXPECT_EQ(back.value().calibration, "");
}

TEST(EncodeTrack, RefusesWhatCannotBeOneValidDatagram) {
  auto nan = example_track();
  nan.position_m[1] = std::numeric_limits<double>::quiet_NaN();
  const auto e1 = encode_track(nan);
  ASSERT_FALSE(e1);
  EXPECT_EQ(e1.error().reason, DropReason::non_finite);
  EXPECT_EQ(e1.error().detail, "position_m[1]: not a finite number");

  auto inf = example_track();
  inf.encoder_age_ms = std::numeric_limits<double>::infinity();
  ASSERT_FALSE(encode_track(inf));
  EXPECT_EQ(encode_track(inf).error().detail, "encoder_age_ms: not a finite number");

  auto empty = example_track();
  empty.target.clear();
  EXPECT_EQ(encode_track(empty).error().reason, DropReason::bad_value);

  auto long_cal = example_track();
  long_cal.calibration = std::string(kMaxCalibrationIdBytes + 1, 'c');
  EXPECT_EQ(encode_track(long_cal).error().reason, DropReason::bad_value);
}

TEST(EncodeTrack, TheLargestTrackFitsOneDatagram) {
  TrackMessage t = example_track();
  t.target = std::string(kMaxTargetBytes, '\x01');  // each byte escapes to 6
  t.calibration = std::string(kMaxCalibrationIdBytes, 'c');
  t.seq = t.source_seq = std::numeric_limits<std::uint64_t>::max();
  t.t_ns = std::numeric_limits<std::int64_t>::min();
  const double longest = -2.2250738585072014e-308;  // 24 characters, the longest a double prints
  t.position_m = {longest, longest, longest};
  t.position_cov_m2 = std::array<double, 6>{longest, longest, longest, longest, longest, longest};
  t.position_sigma_m = std::array<double, 3>{longest, longest, longest};
  t.orientation_wxyz = std::array<double, 4>{longest, longest, longest, longest};
  t.azimuth_deg = t.elevation_deg = t.encoder_age_ms = longest;
  t.status = TrackStatus::time_uncertain;  // the longest status name
  const auto datagram = encode_track(t);
  ASSERT_TRUE(datagram) << datagram.error().detail;
  EXPECT_LE(datagram.value().size(), kMaxTrackBytes);
  // Every number at its longest, the target escaped throughout: 1208 bytes, 192 to spare.
  EXPECT_EQ(datagram.value().size(), 1208u) << datagram.value();

  // The same size with a covariance the decoder takes (negative variances it refuses).
  const double tiny = 2.2250738585072014e-308;
  t.position_cov_m2 = std::array<double, 6>{tiny, 0.0, 0.0, tiny, 0.0, tiny};
  t.position_sigma_m = std::array<double, 3>{tiny, tiny, tiny};
  const auto back = decode_track(encode_track(t).value());
  ASSERT_TRUE(back) << back.error().detail;
  EXPECT_EQ(back.value().target, t.target);
  EXPECT_EQ(back.value().position_cov_m2, t.position_cov_m2);
}

TEST(EncodeTrack, RefusesACalibrationIdThatWouldNeedEscaping) {
  auto t = example_track();
  t.calibration = "cal\"x";
  EXPECT_EQ(encode_track(t).error().detail, "calibration: a character that would need escaping");
  t.calibration = "cal\x01";
  EXPECT_EQ(encode_track(t).error().reason, DropReason::bad_value);
}

TEST(TrackCovariance, RoundTripsAndMustComeWithItsSigma) {
  auto t = example_track();
  t.position_cov_m2 = std::array<double, 6>{0.04, 0.01, -0.002, 0.09, 0.0, 2.25};
  t.position_sigma_m = std::array<double, 3>{0.2, 0.3, 1.5};
  const std::string datagram = encode_track(t).value();
  EXPECT_NE(datagram.find(
                "\"position_cov_m2\":[0.04,0.01,-0.002,0.09,0.0,2.25],\"position_sigma_m\":[0.2,0.3,1.5]"),
            std::string::npos)
      << datagram;
  const auto back = decode_track(datagram);
  ASSERT_TRUE(back) << back.error().detail;
  EXPECT_EQ(back.value().position_sigma_m, t.position_sigma_m);

  auto half = t;
  half.position_sigma_m.reset();
  EXPECT_EQ(encode_track(half).error().reason, DropReason::bad_value);
  std::string no_sigma = datagram;
  no_sigma.erase(no_sigma.find(",\"position_sigma_m\":[0.2,0.3,1.5]"), 33);
  const auto e = decode_track(no_sigma);
  ASSERT_FALSE(e) << no_sigma;
  EXPECT_EQ(e.error().detail, "position_cov_m2 and position_sigma_m: one without the other");
}

TEST(DecodePose, TakesAPositiveSemiDefiniteCovariance) {
  const auto with = [](const char* cov) {
    return std::string(
               R"({"class":"POSE","target":"a","seq":1,"t_ns":5,"position_m":[0,0,100],"position_cov_m2":)") +
           cov + "}";
  };
  const auto ok = decode_pose(with("[0.01,0,0,0.01,0,1]"));
  ASSERT_TRUE(ok) << ok.error().detail;
  EXPECT_EQ(ok.value().position_cov_m2, (std::array<double, 6>{0.01, 0, 0, 0.01, 0, 1}));
  // Perfectly correlated x and y: singular, still a covariance.
  EXPECT_TRUE(decode_pose(with("[1,1,0,1,0,1]")));
  EXPECT_TRUE(decode_pose(with("[0,0,0,0,0,0]")));
  const struct {
    const char* cov;
    DropReason reason;
    const char* detail;
  } bad[] = {
      {"[-1,0,0,1,0,1]", DropReason::bad_value, "position_cov_m2: a variance is negative"},
      {"[1,2,0,1,0,1]", DropReason::bad_value, "position_cov_m2: not positive semi-definite"},
      {"[0,1,0,0,0,0]", DropReason::bad_value, "position_cov_m2: not positive semi-definite"},
      // A correlation of 3 between a large and a tiny variance.
      {"[1,3e-5,0,1e-10,0,1]", DropReason::bad_value, "position_cov_m2: not positive semi-definite"},
      // Pairwise fine, the whole not: correlations 0.9, 0.9 and −0.9.
      {"[1,0.9,0.9,1,-0.9,1]", DropReason::bad_value, "position_cov_m2: not positive semi-definite"},
      {"[1,0,0,1,0]", DropReason::bad_value, "position_cov_m2: expected 6 numbers, got 5"},
      {"[1,0,0,1,0,1e999]", DropReason::non_finite, nullptr},
      {"\"big\"", DropReason::wrong_type, nullptr},
  };
  for (const auto& b : bad) {
    const auto e = decode_pose(with(b.cov));
    ASSERT_FALSE(e) << b.cov;
    EXPECT_EQ(e.error().reason, b.reason) << b.cov << ": " << e.error().detail;
    if (b.detail != nullptr) {
      EXPECT_EQ(e.error().detail, b.detail);
    }
  }
}

TEST(DecodeTrack, RejectsUnknownStatusAndOtherClasses) {
  auto datagram = encode_track(example_track()).value();
  const auto at = datagram.find("\"ok\"");
  datagram.replace(at, 4, "\"sideways\"");
  const auto e = decode_track(datagram);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().reason, DropReason::bad_value);
  EXPECT_EQ(decode_track(kGoodPose).error().reason, DropReason::wrong_class);
}

TEST(TrackStatus, NamesRoundTrip) {
  for (const auto s : {TrackStatus::ok, TrackStatus::uncalibrated, TrackStatus::stale_encoder,
                       TrackStatus::extrapolated, TrackStatus::no_encoder, TrackStatus::time_uncertain}) {
    EXPECT_EQ(parse_track_status(track_status_name(s)), s);
  }
  EXPECT_FALSE(parse_track_status("OK"));
}

TEST(EncodePose, RoundTripsThroughDecodePose) {
  PoseMessage p;
  p.target = "B7";
  p.seq = 42;
  p.t_ns = 1765620000123456789;
  p.position_m = {0.1, -0.2, 1e3};
  p.orientation_wxyz = std::array<double, 4>{0.0, 1.0, 0.0, 0.0};
  const auto datagram = encode_pose(p);
  ASSERT_TRUE(datagram);
  const auto back = decode_pose(datagram.value());
  ASSERT_TRUE(back) << back.error().detail;
  EXPECT_EQ(back.value().target, "B7");
  EXPECT_EQ(back.value().seq, 42u);
  EXPECT_EQ(back.value().t_ns, p.t_ns);
  EXPECT_EQ(back.value().position_m, p.position_m);
  EXPECT_EQ(back.value().orientation_wxyz, p.orientation_wxyz);
}

TEST(HandshakeMessages, RoundTrip) {
  EXPECT_EQ(encode_watch({true, std::nullopt}), R"({"class":"WATCH","enable":true})");
  const auto w = decode_watch(encode_watch({false, "00ff00ff00ff00ff"}));
  ASSERT_TRUE(w) << w.error().detail;
  EXPECT_FALSE(w.value().enable);
  EXPECT_EQ(w.value().cookie, "00ff00ff00ff00ff");

  EXPECT_EQ(decode_watch(R"({"class":"WATCH"})").error().reason, DropReason::missing_field);
  EXPECT_EQ(decode_watch(R"({"class":"WATCH","enable":"yes"})").error().reason, DropReason::wrong_type);
  EXPECT_EQ(decode_watch(R"({"class":"WATCH","enable":true,"cookie":7})").error().reason,
            DropReason::wrong_type);
  EXPECT_TRUE(
      decode_watch(R"({"class":"WATCH","enable":true,"json":true,"scaled":false})"));  // gpsd-style extras

  const std::string challenge = encode_challenge({"0123456789abcdef"});
  EXPECT_EQ(challenge, R"({"class":"CHALLENGE","cookie":"0123456789abcdef"})");
  EXPECT_EQ(decode_challenge(challenge).value().cookie, "0123456789abcdef");

  const auto v = decode_version(encode_version({"0.1.0", 1, 0, 0.25}));
  ASSERT_TRUE(v) << v.error().detail;
  EXPECT_EQ(v.value().release, "0.1.0");
  EXPECT_EQ(v.value().proto_major, 1);
  EXPECT_EQ(v.value().lease_s, 0.25);

  EXPECT_EQ(decode_error(encode_error({"too many subscribers"})).value().message, "too many subscribers");
}

}  // namespace
}  // namespace fieldtrack::daemon
