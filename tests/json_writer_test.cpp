// SPDX-License-Identifier: GPL-3.0-or-later
// The reports' streaming JSON writer, read back by an independent parser (nlohmann-json):
// structure and commas, doubles that read back bit for bit (and stay floating point when
// integral), -0 and non-finite values, string escapes, and bytes that are not UTF-8.

#include "json_writer.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <bit>
#include <cmath>
#include <limits>
#include <random>

using kerf::detail::JsonWriter;

TEST(JsonWriter, NestingAndSeparators) {
  std::string out;
  JsonWriter w(out);
  w.begin_object().field("a", 1).key("b").begin_array().value(true).null().begin_object().end_object().begin_array().end_array().end_array();
  w.field("c", "x").key("d").begin_object().field("e", false).end_object().end_object();
  EXPECT_TRUE(w.complete());
  EXPECT_EQ(out, R"~({"a":1,"b":[true,null,{},[]],"c":"x","d":{"e":false}})~");
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["b"].size(), 4u);
}

TEST(JsonWriter, DoublesReadBackExactly) {
  std::mt19937_64 rng(3);
  std::string out;
  JsonWriter w(out);
  std::vector<double> vs{0.1, 1.0, 100.0, 1e300, 5e-324, 2.2250738585072014e-308, -3.5, 1e21, 123456789012345680.0,
                         std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest()};
  for (int i = 0; i < 20000; ++i) {
    double v;
    do v = std::bit_cast<double>(rng()); while (!std::isfinite(v));
    vs.push_back(v);
  }
  w.begin_array();
  for (double v : vs) w.value(v);
  w.end_array();
  const auto j = nlohmann::json::parse(out);
  ASSERT_EQ(j.size(), vs.size());
  for (std::size_t i = 0; i < vs.size(); ++i) {
    ASSERT_TRUE(j[i].is_number_float()) << "value " << vs[i] << " must stay floating point";
    EXPECT_EQ(j[i].get<double>(), vs[i]);
  }
}

TEST(JsonWriter, IntegralDoublesMinusZeroAndNonFinite) {
  std::string out;
  JsonWriter w(out);
  w.begin_array().value(2.0).value(-0.0).value(std::nan("")).value(INFINITY).value(-INFINITY).value(std::uint64_t{18446744073709551615u}).value(-7).end_array();
  EXPECT_EQ(out, "[2.0,0.0,null,null,null,18446744073709551615,-7]");
}

TEST(JsonWriter, StringsAreEscapedAndValidUtf8) {
  std::string out;
  JsonWriter w(out);
  const std::string nasty = std::string("q\"b\\s/\n\r\t\b\f") + '\x01' + '\x1f' + "é€😀";
  const std::string broken = std::string("a") + '\xff' + "b" + '\xc3' + "c" + '\xed' + '\xa0' + '\x80' + "d" + '\xe0' + '\x80' + '\x80' + "e" + '\xf4' + '\x90' + '\x80' + '\x80';
  w.begin_object().field(nasty, nasty).field("broken", broken).end_object();
  const auto j = nlohmann::json::parse(out);  // throws on invalid UTF-8 or bad escapes
  EXPECT_EQ(j[nasty].get<std::string>(), nasty);
  // Every byte that starts no well-formed sequence (overlong, surrogate, above U+10FFFF, cut
  // short) became one U+FFFD; the ASCII between them survived.
  const std::string r = j["broken"].get<std::string>();
  const std::string fffd = "\xEF\xBF\xBD";
  std::string expected = "a" + fffd + "b" + fffd + "c" + fffd + fffd + fffd + "d" + fffd + fffd + fffd + "e" + fffd + fffd + fffd + fffd;
  EXPECT_EQ(r, expected);
}
