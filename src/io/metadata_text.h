// Internal to io: parsing the text values found in image metadata (GDAL items, sidecars, JSON).
#pragma once

#include <optional>
#include <string>

namespace eogs::io {

// The whole of `text` (surrounding blanks allowed, a leading '+' too) as a double; "nan" and
// "inf" parse (callers reject them with a field name); std::nullopt when it is not a number.
std::optional<double> ParseDouble(const std::string& text);

bool EqualsIgnoringCase(const std::string& a, const std::string& b);

// An acquisition time as ISO 8601 UTC: "20141005160138" (NITF IDATIM, research JSON) ->
// "2014-10-05T16:01:38Z"; "2015-05-20 16:09:12" (GDAL IMAGERY) -> "2015-05-20T16:09:12Z";
// "2015-05-20T16:09:12.123456Z" (DigitalGlobe) is kept. std::nullopt when not recognised.
std::optional<std::string> NormaliseAcquisitionTime(const std::string& text);

}  // namespace eogs::io
