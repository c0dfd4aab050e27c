// CSV fields to RFC 4180: a row keeps its columns whatever a series name holds.
#include "g0lab/io/results.hpp"

#include <gtest/gtest.h>

namespace g0lab::io {
namespace {

TEST(Csv, FieldsAreQuotedWithQuotesDoubled) {
  EXPECT_EQ(csv_field("dense"), "\"dense\"");
  EXPECT_EQ(csv_field("a \"b\", c"), "\"a \"\"b\"\", c\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field(""), "\"\"");
}

} // namespace
} // namespace g0lab::io
