#pragma once
// How the three standard views (axial, coronal, sagittal) of a scan lie on its index grid in the
// radiological convention, whatever the direction matrix: the index axis nearest each patient
// axis (LPS: +x left, +y posterior, +z superior) is taken from the direction matrix (greedily by
// the largest component, so that an oblique stack still gets three distinct axes) and flipped
// where it points the other way. Pictures then show the patient's right on the left (axial,
// coronal), anterior at the top of the axial view and on the left of the sagittal one, superior
// at the top of the coronal and sagittal views. A scan stored with direction (-1,-1,1) (the
// TotalSegmentator example) gives the same pictures as its LPS twin, not their mirror images.
// Used by the skeleton preview and the viewer's slices. Pure; O(1).

#include "skelnav/core/geometry.hpp"

namespace skelnav {

enum class StandardView { axial = 0, coronal = 1, sagittal = 2 };

struct RadiologicalView {
  int depth_axis = 2;            // index axis across the view (constant in a slice; projected in a MIP)
  int column_axis = 0;           // picture column x is this index (dims-1-index when flip_columns)
  int row_axis = 1;              // picture row y (top = 0) is this index (dims-1-index when flip_rows)
  bool flip_columns = false, flip_rows = false;
  const char* name = "";         // "AXIAL", "CORONAL", "SAGITTAL"
  const char* left = "";         // patient directions at the picture's edges: "R", "L", "A", "P", "S", "I"
  const char* right = "";
  const char* top = "";
  const char* bottom = "";
};

RadiologicalView radiological_view(const Geometry& scan, StandardView view);

}  // namespace skelnav
