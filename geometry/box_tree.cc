#include "geometry/box_tree.h"

#include <algorithm>
#include <cstdint>

#include "BulletCollision/BroadphaseCollision/btDbvt.h"

namespace auvhunt::geometry {
namespace {

btDbvtVolume VolumeOf(const Box& b) {
  return btDbvtVolume::FromMM(btVector3(b.min.x(), b.min.y(), b.min.z()),
                              btVector3(b.max.x(), b.max.y(), b.max.z()));
}

// Collects the leaves' box indices (stored in the leaf's data pointer).
struct Collector : btDbvt::ICollide {
  std::vector<int>* out = nullptr;
  void Process(const btDbvtNode* leaf) override {
    out->push_back(static_cast<int>(reinterpret_cast<intptr_t>(leaf->data)));
  }
};

}  // namespace

struct BoxTree::Impl {
  btDbvt tree;
};

BoxTree::BoxTree(const std::vector<Box>& boxes)
    : impl_(std::make_unique<Impl>()), boxes_(boxes), size_(static_cast<int>(boxes.size())) {
  for (size_t i = 0; i < boxes.size(); ++i) {
    impl_->tree.insert(VolumeOf(boxes[i].Inflated(kSlackM)),
                       reinterpret_cast<void*>(static_cast<intptr_t>(i)));
  }
  // A balanced tree for a set that never changes.
  impl_->tree.optimizeTopDown();
}

BoxTree::~BoxTree() = default;

size_t BoxTree::memory_bytes() const {
  const size_t nodes = size_ > 0 ? 2 * static_cast<size_t>(size_) - 1 : 0;
  return sizeof(Impl) + nodes * sizeof(btDbvtNode) + boxes_.capacity() * sizeof(Box);
}

void BoxTree::Overlapping(const Box& query, std::vector<int>* out) const {
  out->clear();
  Collector collector;
  collector.out = out;
  impl_->tree.collideTV(impl_->tree.m_root, VolumeOf(query), collector);
  // The tree's bounds are widened: keep the boxes that really overlap.
  out->erase(std::remove_if(out->begin(), out->end(),
                            [&](int i) {
                              const Box& b = boxes_[i];
                              return !((b.min.array() <= query.max.array()).all() &&
                                       (query.min.array() <= b.max.array()).all());
                            }),
             out->end());
  std::sort(out->begin(), out->end());
}

void BoxTree::AlongRay(const Vec3& from, const Vec3& to, std::vector<int>* out) const {
  out->clear();
  Collector collector;
  collector.out = out;
  btDbvt::rayTest(impl_->tree.m_root, btVector3(from.x(), from.y(), from.z()),
                  btVector3(to.x(), to.y(), to.z()), collector);
  std::sort(out->begin(), out->end());
}

}  // namespace auvhunt::geometry
