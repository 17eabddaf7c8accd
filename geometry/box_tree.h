// A static bounding-volume tree over a layout's boxes (Bullet's btDbvt, the
// tree behind btDbvtBroadphase): which boxes lie near a query, in time that
// grows with the boxes near it rather than with all of them. Bullet's types
// stay inside box_tree.cc.
#ifndef AUVHUNT_GEOMETRY_BOX_TREE_H_
#define AUVHUNT_GEOMETRY_BOX_TREE_H_

#include <cstddef>
#include <memory>
#include <vector>

#include "geometry/box.h"

namespace auvhunt::geometry {

class BoxTree {
 public:
  // Builds the tree once; `boxes` are indexed in their order.
  explicit BoxTree(const std::vector<Box>& boxes);
  ~BoxTree();
  BoxTree(const BoxTree&) = delete;
  BoxTree& operator=(const BoxTree&) = delete;

  // Replaces *out with the indices, ascending, of every box that overlaps
  // `query` (touching counts). Thread-safe, as AlongRay: the tree is
  // read-only after construction and each query keeps its own stack.
  void Overlapping(const Box& query, std::vector<int>* out) const;

  // Replaces *out with the indices, ascending, of the boxes the segment
  // [from, to] may cross: every box it crosses, and perhaps some it passes
  // within a millimetre of (the tree's bounds are widened by kSlackM so
  // rounding never drops a box). For callers that then test each box exactly.
  void AlongRay(const Vec3& from, const Vec3& to, std::vector<int>* out) const;

  // How far the tree's bounds exceed the boxes (m).
  static constexpr double kSlackM = 1e-3;

  int size() const { return size_; }
  // What the tree holds: its nodes (a leaf per box and the inner ones) and
  // its copy of the boxes.
  size_t memory_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Box> boxes_;
  int size_ = 0;
};

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_BOX_TREE_H_
