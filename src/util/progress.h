// Progress reporting from library to caller. The library calls the callback with a fraction in
// [0, 1] and a short message; a false return asks the operation to stop (it then throws
// eogs::Error("... cancelled")). The CLI turns this into GDAL's 0...10...20 progress line.
#pragma once

#include <functional>
#include <string>

namespace eogs::util {

using ProgressFn = std::function<bool(double fraction, const std::string& message)>;

// A callback that reports nothing and never cancels.
inline ProgressFn NoProgress() {
  return [](double, const std::string&) { return true; };
}

// Maps progress of a sub-step onto [begin, end] of the parent's range.
inline ProgressFn SubProgress(const ProgressFn& parent, double begin, double end) {
  return [parent, begin, end](double f, const std::string& msg) {
    return parent ? parent(begin + (end - begin) * f, msg) : true;
  };
}

}  // namespace eogs::util
