#include "splam_mm/bridge/map_conversions.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "splam_mm/bridge/msg_conversions.h"

namespace splam_mm {
namespace bridge {

nav_msgs::OccupancyGrid toGridMsg(const core::OccupancyGrid& grid, const std::string& frame, const ros::Time& stamp) {
  nav_msgs::OccupancyGrid msg;
  toMsg(grid, &msg);
  msg.header.frame_id = frame;
  msg.header.stamp = stamp;
  msg.info.map_load_time = stamp;
  return msg;
}

void toMsg(const core::ColoredCloud& cloud, sensor_msgs::PointCloud2* msg) {
  msg->height = 1;
  msg->width = static_cast<uint32_t>(cloud.size());
  msg->is_bigendian = false;
  msg->is_dense = true;
  msg->point_step = 16;
  msg->row_step = msg->point_step * msg->width;
  msg->fields.clear();
  const char* names[] = {"x", "y", "z", "rgb"};
  for (uint32_t i = 0; i < 4; ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = 4 * i;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    msg->fields.push_back(f);
  }
  msg->data.resize(static_cast<size_t>(msg->row_step));
  uint8_t* out = msg->data.data();
  for (const core::ColoredPoint& c : cloud) {
    const float xyz[3] = {c.p.x(), c.p.y(), c.p.z()};
    const uint32_t rgb = (static_cast<uint32_t>(c.r) << 16) | (static_cast<uint32_t>(c.g) << 8) | c.b;
    std::memcpy(out, xyz, sizeof(xyz));
    std::memcpy(out + 12, &rgb, sizeof(rgb));  // little-endian host (x86/ARM Linux), is_bigendian false
    out += msg->point_step;
  }
}

std_msgs::ColorRGBA heightColor(double h) {
  std_msgs::ColorRGBA color;
  color.a = 1.0;
  h -= std::floor(h);
  h *= 6.0;
  const int i = static_cast<int>(std::floor(h));
  double f = h - i;
  if (!(i & 1)) f = 1.0 - f;  // even sector: falling
  const float n = static_cast<float>(1.0 - f);
  switch (i) {
    case 0: color.r = 1; color.g = n; color.b = 0; break;
    case 1: color.r = n; color.g = 1; color.b = 0; break;
    case 2: color.r = 0; color.g = 1; color.b = n; break;
    case 3: color.r = 0; color.g = n; color.b = 1; break;
    case 4: color.r = n; color.g = 0; color.b = 1; break;
    default: color.r = 1; color.g = 0; color.b = n; break;  // 5
  }
  return color;
}

visualization_msgs::MarkerArray toMarkers(const std::vector<core::OccupiedCell>& cells,
                                          const std::vector<double>& cell_sizes, const std::string& frame,
                                          const ros::Time& stamp) {
  visualization_msgs::MarkerArray out;
  out.markers.resize(cell_sizes.size());
  double min_z = 0.0, max_z = 0.0;
  if (!cells.empty()) {
    const auto mm = std::minmax_element(cells.begin(), cells.end(), [](const core::OccupiedCell& a,
                                                                        const core::OccupiedCell& b) {
      return a.center.z() < b.center.z();
    });
    min_z = mm.first->center.z();
    max_z = mm.second->center.z();
  }
  for (const core::OccupiedCell& c : cells) {
    if (c.depth < 0 || c.depth >= static_cast<int>(cell_sizes.size())) continue;
    visualization_msgs::Marker& m = out.markers[static_cast<size_t>(c.depth)];
    geometry_msgs::Point p;
    p.x = c.center.x();
    p.y = c.center.y();
    p.z = c.center.z();
    m.points.push_back(p);
    const double ratio = max_z > min_z ? (c.center.z() - min_z) / (max_z - min_z) : 0.0;
    m.colors.push_back(heightColor(0.8 * (1.0 - ratio)));
  }
  for (size_t d = 0; d < out.markers.size(); ++d) {
    visualization_msgs::Marker& m = out.markers[d];
    m.header.frame_id = frame;
    m.header.stamp = stamp;
    m.ns = "occupied_cells";
    m.id = static_cast<int32_t>(d);
    m.type = visualization_msgs::Marker::CUBE_LIST;
    m.action = m.points.empty() ? visualization_msgs::Marker::DELETE : visualization_msgs::Marker::ADD;
    m.scale.x = m.scale.y = m.scale.z = cell_sizes[d];
    m.pose.orientation.w = 1.0;
    m.color.a = 1.0;
  }
  return out;
}

}  // namespace bridge
}  // namespace splam_mm
