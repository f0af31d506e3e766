// Image folders and camera intrinsics from files, for the command-line tools (splam_lcd) and the
// replay of recorded image sequences.
#pragma once

#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/node.h"
#include "splam_mm/core/vision/image.h"

namespace splam_mm {
namespace core {

/** By extension, case-insensitive: jpg jpeg png bmp pgm ppm pnm tif tiff webp. */
bool hasImageExtension(const std::string& path);
/** Natural order of file names: runs of digits compare as numbers ("2.jpg" < "10.jpg"), the rest
 *  character by character; names equal that way ("01" and "1") are ordered by the plain string. */
bool naturalLess(const std::string& a, const std::string& b);
/** Regular files of `dir` with an image extension, full paths in the natural order of their file
 *  names (naturalLess), so that 1.jpg ... 84.jpg come as numbered. */
Status listImageFiles(const std::string& dir, std::vector<std::string>* paths);
/** The file name without folder and extension. */
std::string fileStem(const std::string& path);
std::string fileName(const std::string& path);
/** "fx,fy,cx,cy", or a calibration YAML whose camera_matrix is an OpenCV matrix or a map with a
 *  9-value `data` (rtabmap / ROS camera_info style). Sets fx, fy, cx, cy only. */
Status parseIntrinsics(const std::string& spec, CameraModel* camera);
/** Downscales (area interpolation) so that the longer side is at most max_side; 0 = no limit. */
void limitImageSize(ImageU8* image, int max_side);

}  // namespace core
}  // namespace splam_mm
