#pragma once
// Skeleton exports for the tools our users live in (docs/formats.md). Coordinates
// are physical millimetres in LPS, as in the scan's DICOM/ITK geometry. Every
// writer is atomic (no partial file on failure).

#include <filesystem>

#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav {

/// VTK legacy polydata (ParaView, VTK): one polyline cell per path, then one per link (a
/// loop the spanning tree cut: path_id -1 - its index, level -1, dfs_mm -1); point data
/// radius_mm and dfs_mm; cell data path_id and level.
void write_skeleton_vtk(const Skeleton& skeleton, const std::filesystem::path& path);

/// SWC (neuroscience tools): one tree rooted at the source S; a branch hangs off
/// its attachment point. Type = 5 + level (5: main centerline, 6: first-level
/// branches, ...); radius in mm. SWC holds trees only: links are left out.
void write_skeleton_swc(const Skeleton& skeleton, const std::filesystem::path& path);

/// 3D Slicer markups (.mrk.json): one open curve per path and per link ("Link-N", magenta),
/// "coordinateSystem": "LPS", so the curves overlay the scan they came from.
void write_skeleton_markups(const Skeleton& skeleton, const std::filesystem::path& path);

/// CSV, one row per point: path_id, level, parent, point_index, i, j, k, x_mm, y_mm,
/// z_mm, radius_mm, dfs_mm; then the links' points (path_id -1 - link index, level -1,
/// parent = the link's first path, dfs_mm empty).
void write_skeleton_csv(const Skeleton& skeleton, const std::filesystem::path& path);

}  // namespace skelnav
