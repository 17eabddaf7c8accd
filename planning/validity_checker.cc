#include "planning/validity_checker.h"

#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <cmath>

#include "common/check.h"

namespace auvhunt::planning {

struct ValidityChecker::Impl {
  std::shared_ptr<fcl::Sphered> sphere;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> boxes;
  std::vector<geometry::Box> now;  // the world's boxes at the set time
};

ValidityChecker::ValidityChecker(const geometry::World& world, const ValidityConfig& config)
    : world_(world), config_(config), impl_(std::make_unique<Impl>()) {
  AUVHUNT_CHECK(config.clearance_m >= 0.0 && config.wall_margin_m >= 0.0 &&
                config.depth_margin_m >= 0.0 && config.motion_resolution_m > 0.0);
  const geometry::CapsuleShape& capsule = world.options().capsule;
  inflation_ = 0.5 * capsule.length + capsule.radius + config.clearance_m;
  impl_->now = world.boxes();
  if (config.backend == ValidityBackend::kFcl) {
    impl_->sphere = std::make_shared<fcl::Sphered>(inflation_);
    for (const auto& b : world.boxes()) {
      const Vec3 size = b.Size();
      fcl::Transform3d tf = fcl::Transform3d::Identity();
      tf.translation() = b.Center();
      impl_->boxes.push_back(std::make_unique<fcl::CollisionObjectd>(
          std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z()), tf));
    }
  }
}

ValidityChecker::~ValidityChecker() = default;

void ValidityChecker::SetObstacleTime(double time_s) {
  if (!world_.has_moving_obstacles()) return;
  impl_->now = world_.BoxesAt(time_s);
  for (size_t i = 0; i < impl_->boxes.size(); ++i) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = impl_->now[i].Center();
    impl_->boxes[i]->setTransform(tf);
    impl_->boxes[i]->computeAABB();
  }
}

const std::vector<geometry::Box>& ValidityChecker::boxes() const { return impl_->now; }

bool ValidityChecker::IsFree(const Vec3& p) const {
  const geometry::Box& v = world_.volume();
  for (int a = 0; a < 3; ++a) {
    const double m = a == 2 ? config_.depth_margin_m : config_.wall_margin_m;
    if (!(p[a] >= v.min[a] + m && p[a] <= v.max[a] - m)) return false;  // NaN is invalid
  }
  if (impl_->now.empty()) return !world_.PointInObstacle(p, inflation_);
  if (config_.backend == ValidityBackend::kExact) {
    for (const auto& b : impl_->now) {
      if (b.Distance(p) <= inflation_) return false;
    }
    return true;
  }
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.translation() = p;
  fcl::CollisionObjectd probe(impl_->sphere, tf);
  fcl::CollisionRequestd request;
  for (const auto& box : impl_->boxes) {
    fcl::CollisionResultd result;
    if (fcl::collide(&probe, box.get(), request, result) > 0) return false;
  }
  return true;
}

bool ValidityChecker::IsValid(const Vec3& p, const std::vector<KeepOut>* keep_out) const {
  if (keep_out != nullptr) {
    for (const auto& k : *keep_out) {
      if ((p - k.centre).squaredNorm() < k.radius * k.radius) return false;
    }
  }
  return IsFree(p);
}

bool ValidityChecker::MotionValid(const Vec3& a, const Vec3& b,
                                  const std::vector<KeepOut>* keep_out) const {
  const double d = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(d / config_.motion_resolution_m)));
  for (int i = 0; i <= n; ++i) {
    if (!IsValid(a + (static_cast<double>(i) / n) * (b - a), keep_out)) return false;
  }
  return true;
}

}  // namespace auvhunt::planning
