#pragma once
// The topology of a region: its components, cavities and loops (Betti numbers b0, b2, b1),
// the region taken as the union of its voxels as closed cubes (so 26-connected, the way the
// tree and the DFB see it) and the rest of space as the open complement (6-connected, the way
// fill_holes sees it).
//
// Why: a loop of the region (a handle: the circle of Willis, two loops of a colon whose walls
// touch) is what the loop closures look for. A region without one has none to find, so that
// search, a pass over every voxel's neighbours, is skipped, and no contact in it can come out
// as a false link.
//
// How: the Euler characteristic chi = V - E + F - C of the cubical complex, from the runs of
// the box's rows along x (each vertex, edge and face counted once, on the lattice line it lies
// on: present when any voxel around it is in the region, so a union of the runs of the rows
// around the line), and b0 and b2 from the same runs (26-adjacent region runs joined; 6-adjacent
// runs of the complement between a row's runs joined, those beside a row's outer part or an
// empty row being outside); then b1 = b0 + b2 - chi.
// Cost: O(box rows + region voxels + runs); memory: 8 bytes a box row, 16 a run.

#include <cstdint>

#include "skelnav/core/region.hpp"

namespace skelnav {

struct RegionTopology {
  int64_t euler_characteristic = 0;
  int64_t components = 0;  // b0, 26-connected
  int64_t cavities = 0;    // b2: parts of the complement enclosed by the region (6-connected)
  int64_t loops = 0;       // b1 = components + cavities - euler_characteristic
};

RegionTopology region_topology(const Region& region);

}  // namespace skelnav
