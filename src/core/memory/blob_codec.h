// Internal: binary encoding of the structured blobs of LTM (little-endian, a leading format byte).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {
namespace blob {

std::vector<uint8_t> encodeScan(const LaserScan2D& scan);
bool decodeScan(const void* data, size_t size, LaserScan2D* scan);

std::vector<uint8_t> encodeCamera(const CameraModel& camera);
bool decodeCamera(const void* data, size_t size, CameraModel* camera);

std::vector<uint8_t> encodeWords(const std::vector<VisualWord>& words);
bool decodeWords(const void* data, size_t size, std::vector<VisualWord>* words);

/** The 6 upper-triangle values of a symmetric 3x3 matrix. */
std::vector<uint8_t> encodeInformation(const Eigen::Matrix3d& information);
bool decodeInformation(const void* data, size_t size, Eigen::Matrix3d* information);

}  // namespace blob
}  // namespace core
}  // namespace splam_mm
