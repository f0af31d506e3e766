// Conversions of the map outputs: the 2D occupancy grid -> a stamped nav_msgs/OccupancyGrid (the
// `map` topic and `static_map` service); a coloured core cloud -> sensor_msgs/PointCloud2 (x y z rgb)
// and OctoMap occupied cells -> visualization_msgs/MarkerArray (one CUBE_LIST per tree depth,
// coloured by height, like octomap_server's occupied_cells_vis_array), since octomap_msgs is not
// packaged on Debian. Pure functions: no node handle.
#pragma once

#include <string>
#include <vector>

#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/ColorRGBA.h>
#include <visualization_msgs/MarkerArray.h>

#include "splam_mm/core/laser/occupancy_grid.h"
#include "splam_mm/core/vision/cloud_map.h"
#include "splam_mm/core/vision/octo_map.h"

namespace splam_mm {
namespace bridge {

/** The grid as map_server publishes it: cells (-1 unknown, 0 free, 100 occupied, row-major from
 *  the origin, x along a row), resolution (m/cell), width and height (cells), origin (m, the corner
 *  of cell (0, 0), no rotation); header.frame_id = `frame` (the map frame), header.stamp and
 *  info.map_load_time = `stamp` (the stamp of the frame the map was last updated with). */
nav_msgs::OccupancyGrid toGridMsg(const core::OccupancyGrid& grid, const std::string& frame, const ros::Time& stamp);

/** Points -> an unorganized cloud (height 1, little endian, dense): fields x, y, z (FLOAT32, m, at
 *  offsets 0, 4, 8) and rgb (FLOAT32 at 12 holding the bits 0x00RRGGBB, PCL's convention, which
 *  rviz colours by), point_step 16. The header is left to the caller. */
void toMsg(const core::ColoredCloud& cloud, sensor_msgs::PointCloud2* msg);

/** octomap_server's height colour: h in [0, 1] (wrapped) around the hue circle, full saturation
 *  and value (h 0 red, 1/3 green, 2/3 blue); alpha 1. */
std_msgs::ColorRGBA heightColor(double h);

/** Occupied cells -> tree_depth + 1 markers (namespace "occupied_cells", id = depth, CUBE_LIST of
 *  the cells of that depth, scale = cell_sizes[depth]), ADD when they have cells, DELETE otherwise.
 *  Each cube is coloured heightColor(0.8 * (1 - (z - min_z) / (max_z - min_z))) over the cells'
 *  own z range (top red, bottom violet; 0.8 for all when every cell is at one height).
 *  `cell_sizes` gives the side (m) of a cell at each depth 0 .. tree_depth. */
visualization_msgs::MarkerArray toMarkers(const std::vector<core::OccupiedCell>& cells,
                                          const std::vector<double>& cell_sizes, const std::string& frame,
                                          const ros::Time& stamp);

}  // namespace bridge
}  // namespace splam_mm
