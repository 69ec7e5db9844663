#pragma once
// The marked-points CSV of edgegrasp-calibrate: one "u,v,x_mm,y_mm" per line (pixels with the
// pixel-corner origin, table millimetres). '#' starts a comment to the end of the line; blank
// lines are skipped; the first non-comment line may be a header (any line that is not four
// numbers); spaces around fields are ignored.
#include <string>
#include <string_view>
#include <vector>

#include "edgegrasp/edge_fw/calib/table_fit.hpp"
#include "edgegrasp/edge_fw/result.hpp"

namespace edgegrasp::edge_fw::calib {

/// kParse naming "line N" for a line that is not four finite numbers (after the header).
Result<std::vector<PointCorrespondence>> parse_point_csv(std::string_view text);
Result<std::vector<PointCorrespondence>> load_point_csv(const std::string& path);

}  // namespace edgegrasp::edge_fw::calib
