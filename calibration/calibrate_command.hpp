// What `dock6d calibrate hand-eye|chain|intrinsics` does, apart from
// parsing its options (tools/cli/calibrate.cpp): read the dataset, detect
// the board, solve, print the summary, write calibration.yaml atomically.
#pragma once

#include <ostream>
#include <string>

namespace dock6d::calibration {

struct CalibrateRequest {
  std::string mode;                // hand-eye | chain | intrinsics
  std::string data_dir;            // the dataset folder
  std::string chain_path;          // chain mode: the chain file
  std::string out_path;            // calibration.yaml to write; intrinsics: empty prints it
  bool refine_intrinsics = false;  // hand-eye: refine the intrinsics too
};

// Exit code: 0 written; 1 the solver gave no usable answer (nothing
// written); 2 bad input or degenerate data (nothing written), the reason
// on `err` as file:line:column or in words.
int run_calibrate(const CalibrateRequest& request, std::ostream& out, std::ostream& err);

}  // namespace dock6d::calibration
