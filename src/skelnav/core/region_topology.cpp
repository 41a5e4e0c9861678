#include "skelnav/core/region_topology.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <span>
#include <vector>

#include "skelnav/core/union_find.hpp"

namespace skelnav {
namespace {

struct Run {
  int64_t begin, end;  // x in [begin, end) of one box row
};

// The region's runs along x, row by row (rows in ascending j + ny k, the order of the box
// indices), and a row's runs by its (j, k).
class RowRuns {
 public:
  explicit RowRuns(const Region& region)
      : nx_(region.box_dims()[0]), ny_(region.box_dims()[1]), nz_(region.box_dims()[2]),
        slot_(static_cast<size_t>(ny_ * nz_), -1) {
    int64_t row = -1, row_end = 0;  // the row of the last voxel, and its end's box index
    for (const int64_t b : region.box_indices()) {
      if (b >= row_end) {  // (a division a row, not a voxel)
        row = b / nx_;
        row_end = (row + 1) * nx_;
        slot_[static_cast<size_t>(row)] = static_cast<int64_t>(rows_.size());
        rows_.push_back(row);
        first_.push_back(static_cast<int64_t>(runs_.size()));
        runs_.push_back({b - row * nx_, b - row * nx_ + 1});
      } else if (const int64_t x = b - row * nx_; runs_.back().end == x) {
        ++runs_.back().end;
      } else {
        runs_.push_back({x, x + 1});
      }
    }
    first_.push_back(static_cast<int64_t>(runs_.size()));
  }
  int64_t ny() const { return ny_; }
  int64_t nz() const { return nz_; }
  const std::vector<int64_t>& rows() const { return rows_; }
  int64_t first_run_of(size_t row_slot) const { return first_[row_slot]; }
  const std::vector<Run>& runs() const { return runs_; }
  /// Row slot of row (j, k), -1 when it holds no region voxel (or lies outside the box).
  int64_t slot_of(int64_t j, int64_t k) const {
    if (j < 0 || k < 0 || j >= ny_ || k >= nz_) return -1;
    return slot_[static_cast<size_t>(j + ny_ * k)];
  }
  std::span<const Run> runs_of_slot(int64_t slot) const {
    if (slot < 0) return {};
    const auto s = static_cast<size_t>(slot);
    return {runs_.data() + first_[s], static_cast<size_t>(first_[s + 1] - first_[s])};
  }
  std::span<const Run> runs_of(int64_t j, int64_t k) const { return runs_of_slot(slot_of(j, k)); }

 private:
  int64_t nx_, ny_, nz_;
  std::vector<int64_t> slot_;   // by row j + ny k: its index in rows_, or -1
  std::vector<int64_t> rows_;   // the rows holding region voxels, ascending
  std::vector<int64_t> first_;  // their first run, and one past the last run
  std::vector<Run> runs_;
};

// The length of the union of the runs of up to four rows, each run grown by `grow` at its end
// (1: the lattice points or edges the voxels touch along x, not the voxels). The rows' runs are
// taken in order of their starts, the rows merged as they go (no copy, no sort).
template <size_t N>
int64_t union_length(const std::array<std::span<const Run>, N>& rows, int64_t grow) {
  std::array<size_t, N> next{};
  int64_t length = 0, covered_to = std::numeric_limits<int64_t>::min();
  while (true) {
    size_t from = N;
    for (size_t r = 0; r < N; ++r)
      if (next[r] < rows[r].size() && (from == N || rows[r][next[r]].begin < rows[from][next[from]].begin)) from = r;
    if (from == N) return length;
    const Run& run = rows[from][next[from]++];
    const int64_t b = std::max(run.begin, covered_to), e = run.end + grow;
    if (e > b) length += e - b;
    covered_to = std::max(covered_to, e);
  }
}

// chi = V - E + F - C of the voxels as closed unit cubes. Lattice line (j, k) (y = j, z = k)
// carries the vertices and x-edges of the four rows around it, the y-faces between rows
// (j - 1, k) and (j, k), the z-faces between (j, k - 1) and (j, k), the y-edges at z = k of row
// j, the z-edges at y = j of slice k, and row (j, k)'s x-faces: each counted once.
int64_t euler_characteristic(const Region& region, const RowRuns& rr) {
  int64_t vertices = 0, edges = 0, faces = 0;
  for (int64_t k = 0; k <= rr.nz(); ++k)
    for (int64_t j = 0; j <= rr.ny(); ++j) {
      const std::span<const Run> here = rr.runs_of(j, k), below = rr.runs_of(j - 1, k), back = rr.runs_of(j, k - 1),
                                 diagonal = rr.runs_of(j - 1, k - 1);
      if (here.empty() && below.empty() && back.empty() && diagonal.empty()) continue;
      const std::array<std::span<const Run>, 4> around{here, below, back, diagonal};
      const std::array<std::span<const Run>, 2> y_pair{below, here}, z_pair{back, here};
      const std::array<std::span<const Run>, 1> row{here};
      vertices += union_length(around, 1);
      edges += union_length(around, 0) + union_length(z_pair, 1) + union_length(y_pair, 1);
      faces += union_length(y_pair, 0) + union_length(z_pair, 0) + union_length(row, 1);
    }
  return vertices - edges + faces - region.size();
}

// Whether x ranges [a, b) and [c, d) overlap, each grown by `grow` on both sides.
bool overlap(const Run& p, const Run& q, int64_t grow) { return q.begin < p.end + grow && p.begin < q.end + grow; }

// b0: the region's runs joined where 26-adjacent (rows j + 1 or k + 1 apart, x within one).
int64_t count_components(const RowRuns& rr) {
  std::vector<int64_t> parent(rr.runs().size());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int64_t>(i);
  const int64_t ny = rr.ny();
  constexpr std::array<std::array<int64_t, 2>, 4> kForward{{{1, 0}, {-1, 1}, {0, 1}, {1, 1}}};  // (dj, dk)
  for (size_t s = 0; s < rr.rows().size(); ++s) {
    const int64_t j = rr.rows()[s] % ny, k = rr.rows()[s] / ny;
    const std::span<const Run> mine = rr.runs_of_slot(static_cast<int64_t>(s));
    for (const auto& [dj, dk] : kForward) {
      const int64_t other = rr.slot_of(j + dj, k + dk);
      if (other < 0) continue;
      const int64_t first_mine = rr.first_run_of(s), first_other = rr.first_run_of(static_cast<size_t>(other));
      const std::span<const Run> theirs = rr.runs_of_slot(other);
      for (size_t a = 0, b = 0; a < mine.size() && b < theirs.size();) {
        if (overlap(mine[a], theirs[b], 1)) {
          const int64_t ra = detail::find_root(parent, first_mine + static_cast<int64_t>(a)),
                        rb = detail::find_root(parent, first_other + static_cast<int64_t>(b));
          parent[static_cast<size_t>(std::max(ra, rb))] = std::min(ra, rb);
        }
        // (Advance whichever run ends first: the other may still touch the next one.)
        if (mine[a].end < theirs[b].end) ++a;
        else ++b;
      }
    }
  }
  int64_t roots = 0;
  for (size_t i = 0; i < parent.size(); ++i) roots += parent[i] == static_cast<int64_t>(i);
  return roots;
}

// b2: the gaps between a row's runs, joined where 6-adjacent (a row j or k apart, x
// overlapping); a gap beside a row with no region voxels there, or beside the part of a row
// before its first run or after its last, reaches the box's faces: outside (node 0).
int64_t count_cavities(const RowRuns& rr) {
  std::vector<Run> gaps;
  std::vector<int64_t> first_gap(rr.rows().size() + 1);
  for (size_t s = 0; s < rr.rows().size(); ++s) {
    first_gap[s] = static_cast<int64_t>(gaps.size());
    const std::span<const Run> r = rr.runs_of_slot(static_cast<int64_t>(s));
    for (size_t i = 1; i < r.size(); ++i) gaps.push_back({r[i - 1].end, r[i].begin});
  }
  first_gap.back() = static_cast<int64_t>(gaps.size());
  if (gaps.empty()) return 0;
  std::vector<int64_t> parent(gaps.size() + 1);  // node 0: outside; gap g is node g + 1
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int64_t>(i);
  const auto join = [&](int64_t a, int64_t b) {
    const int64_t ra = detail::find_root(parent, a), rb = detail::find_root(parent, b);
    parent[static_cast<size_t>(std::max(ra, rb))] = std::min(ra, rb);
  };
  const int64_t ny = rr.ny();
  constexpr std::array<std::array<int64_t, 2>, 4> kSides{{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};  // (dj, dk)
  for (size_t s = 0; s < rr.rows().size(); ++s) {
    const int64_t j = rr.rows()[s] % ny, k = rr.rows()[s] / ny;
    const std::span<const Run> mine(gaps.data() + first_gap[s], static_cast<size_t>(first_gap[s + 1] - first_gap[s]));
    for (const auto& [dj, dk] : kSides) {
      const int64_t other = rr.slot_of(j + dj, k + dk);
      for (size_t a = 0; a < mine.size(); ++a) {
        const int64_t node = first_gap[s] + static_cast<int64_t>(a) + 1;
        const std::span<const Run> runs = rr.runs_of_slot(other);
        if (runs.empty() || mine[a].begin < runs.front().begin || mine[a].end > runs.back().end) {
          join(node, 0);
          continue;
        }
        const auto o = static_cast<size_t>(other);
        for (int64_t g = first_gap[o]; g < first_gap[o + 1]; ++g)
          if (overlap(mine[a], gaps[static_cast<size_t>(g)], 0)) join(node, g + 1);
      }
    }
  }
  int64_t enclosed = 0;
  for (size_t i = 1; i < parent.size(); ++i) enclosed += parent[i] == static_cast<int64_t>(i);
  return enclosed;
}

}  // namespace

RegionTopology region_topology(const Region& region) {
  RegionTopology t;
  if (region.empty()) return t;
  const RowRuns rr(region);
  t.euler_characteristic = euler_characteristic(region, rr);
  t.components = count_components(rr);
  t.cavities = count_cavities(rr);
  t.loops = t.components + t.cavities - t.euler_characteristic;
  return t;
}

}  // namespace skelnav
