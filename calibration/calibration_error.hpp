// The two ways a calibration run fails on its data, and nothing else: the
// files are wrong (DataError, with file:line:column) or the data cannot
// determine the parameters (DegenerateDataError, with the reason). The
// `dock6d calibrate` command maps both to exit code 2.
#pragma once

#include <stdexcept>
#include <string>

namespace dock6d::calibration {

// A dataset or chain file that is missing, unreadable or malformed. what()
// is "file:line:column: what is wrong, what was expected" (line and column
// 1-based; 1:1 when the whole file is at fault).
class DataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Data that is well-formed but cannot determine what is asked: too few
// poses, too little rotation, a board the images do not show. what() says
// which and what would be needed.
class DegenerateDataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dock6d::calibration
