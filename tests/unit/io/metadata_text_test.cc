// Parsing of metadata text values: numbers as vendors write them, acquisition times to ISO 8601.
#include "io/metadata_text.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eogs::io {
namespace {

TEST(MetadataText, ParseDoubleAcceptsVendorSpellingsAndRejectsJunk) {
  EXPECT_EQ(ParseDouble("+50.8"), 50.8);                     // research JSON sun_elevation
  EXPECT_EQ(ParseDouble(" -6.181087E-03 "), -6.181087E-03);  // .RPB coefficient
  EXPECT_EQ(ParseDouble("\"150.3\""), 150.3);                // quoted IMD value
  EXPECT_TRUE(std::isnan(*ParseDouble("nan")));  // parsed, rejected later with its field name
  EXPECT_FALSE(ParseDouble("12abc").has_value());
  EXPECT_FALSE(ParseDouble("").has_value());
}

TEST(MetadataText, AcquisitionTimesBecomeIso8601Utc) {
  EXPECT_EQ(NormaliseAcquisitionTime("20141005160138"), "2014-10-05T16:01:38Z");
  EXPECT_EQ(NormaliseAcquisitionTime("2015-05-20 16:09:12"), "2015-05-20T16:09:12Z");
  EXPECT_EQ(NormaliseAcquisitionTime("2015-09-30T10:56:56.973685Z"), "2015-09-30T10:56:56.973685Z");
  EXPECT_FALSE(NormaliseAcquisitionTime("yesterday").has_value());
  EXPECT_FALSE(NormaliseAcquisitionTime("2014100516").has_value());
}

}  // namespace
}  // namespace eogs::io
