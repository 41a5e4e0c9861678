#include "skelnav/render/radiological_axes.hpp"

#include <cmath>

namespace skelnav {

RadiologicalView radiological_view(const Geometry& g, StandardView view) {
  // index_of_patient[p]: the index axis whose direction lies nearest patient axis p.
  int index_of_patient[3] = {0, 1, 2};
  bool used_index[3] = {false, false, false}, used_patient[3] = {false, false, false};
  for (int round = 0; round < 3; ++round) {
    double best = -1;
    int bp = 0, ba = 0;
    for (int p = 0; p < 3; ++p)
      for (int a = 0; a < 3; ++a) {
        if (used_patient[p] || used_index[a]) continue;
        const double c = std::abs(g.direction[static_cast<size_t>(3 * p + a)]);
        if (c > best) {  // ties: the lower patient axis, then the lower index axis
          best = c;
          bp = p;
          ba = a;
        }
      }
    index_of_patient[bp] = ba;
    used_patient[bp] = used_index[ba] = true;
  }
  auto positive = [&](int patient) {
    return g.direction[static_cast<size_t>(3 * patient + index_of_patient[patient])] >= 0;
  };
  RadiologicalView v;
  // Columns grow toward the patient's left (+x; sagittal: posterior, +y); rows grow toward
  // posterior (axial, +y) or inferior (coronal, sagittal: -z).
  int normal = 2, column = 0, row = 1;
  bool rows_with_positive = true;
  if (view == StandardView::axial) {
    v = {2, 0, 1, false, false, "AXIAL", "R", "L", "A", "P"};
  } else if (view == StandardView::coronal) {
    normal = 1, column = 0, row = 2, rows_with_positive = false;
    v = {1, 0, 2, false, false, "CORONAL", "R", "L", "S", "I"};
  } else {
    normal = 0, column = 1, row = 2, rows_with_positive = false;
    v = {0, 1, 2, false, false, "SAGITTAL", "A", "P", "S", "I"};
  }
  v.depth_axis = index_of_patient[normal];
  v.column_axis = index_of_patient[column];
  v.row_axis = index_of_patient[row];
  v.flip_columns = !positive(column);
  v.flip_rows = positive(row) != rows_with_positive;
  return v;
}

}  // namespace skelnav
