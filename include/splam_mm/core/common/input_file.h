// Input files given by a user (logs, pose graphs, bags, worlds): a missing path or a directory
// where a file is expected is refused up front with a message naming the path, instead of reading
// as an empty input.
#pragma once

#include <string>

#include "splam_mm/core/common/status.h"

namespace splam_mm {
namespace core {

/** Ok when `path` can be opened as a file (a regular file, or a pipe or device such as /dev/stdin).
 *  kNotFound "<what> '<path>' does not exist", kInvalidArgument "<what> '<path>' is a directory,
 *  not a file". `what` names the input, e.g. "CARMEN log". */
Status checkInputFile(const std::string& path, const std::string& what);

}  // namespace core
}  // namespace splam_mm
