// The sonar's ray grid: every horizontal ray's answer is the brute-force
// minimum over all boxes, bit for bit, wherever the ray starts and however
// it points (along the grid's axes, through its corners, from outside it).
#include "geometry/box_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "common/angles.h"
#include "geometry/ray_box.h"

namespace auvhunt::geometry {
namespace {

double BruteForce(const std::vector<Box>& boxes, const Vec3& o, const Vec3& d, double range) {
  double best = range;
  for (const Box& b : boxes) best = std::min(best, RayBoxDistance(o, d, b, best));
  return best;
}

TEST(BoxGridTest, EveryRayFindsTheBruteForceMinimum) {
  for (int count : {1, 7, 300, 4096}) {
    std::mt19937_64 rng(count);
    std::uniform_real_distribution<double> xy(0, 500), size(0.001, 12), z(0, 200);
    std::vector<Box> boxes;
    for (int i = 0; i < count; ++i) {
      const Vec3 lo(xy(rng), xy(rng), z(rng) * 0.5);
      boxes.push_back(Box{lo, lo + Vec3(size(rng), size(rng), 20 + z(rng) * 0.5)});
    }
    BoxGrid grid(boxes);
    std::uniform_real_distribution<double> start(-60, 560), angle(-kPi, kPi);
    int hits = 0;
    for (int r = 0; r < 20000; ++r) {
      const Vec3 o(start(rng), start(rng), z(rng));
      double a = angle(rng);
      if (r % 10 == 0) a = (r / 10 % 8) * 0.25 * kPi;  // axes and diagonals
      const Vec3 d(std::cos(a), std::sin(a), 0.0);
      const double range = r % 3 == 0 ? 50.0 : 400.0;
      const double expected = BruteForce(boxes, o, d, range);
      ASSERT_EQ(grid.CastHorizontal(o, d, range), expected)
          << count << " boxes, ray " << r << " from " << o.transpose() << " at " << a;
      hits += expected < range;
    }
    EXPECT_GT(hits, count >= 300 ? 2000 : 10) << count;  // the rays do meet boxes
  }
}

// The index of the first of values[from, to) equal to their minimum.
int FirstNearest(const std::vector<double>& values, int from, int to) {
  return static_cast<int>(std::min_element(values.begin() + from, values.begin() + to) -
                          values.begin());
}

TEST(BoxGridTest, AFanGivesEachGroupTheNearestHitAndFirstRayOfItsRaysCastOneByOne) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> xy(0, 500), size(0.001, 12), z(0, 200);
  // Boxes of every size at every depth, and a dense field of thin pillars.
  std::vector<std::vector<Box>> sets(2);
  for (int i = 0; i < 3000; ++i) {
    const Vec3 lo(xy(rng), xy(rng), z(rng) * 0.5);
    sets[0].push_back(Box{lo, lo + Vec3(size(rng), size(rng), 20 + z(rng) * 0.5)});
  }
  for (int i = 0; i < 4096; ++i) {
    const Vec3 lo(xy(rng), xy(rng), 0);
    sets[1].push_back(Box{lo, lo + (i % 2 ? Vec3(1, 6, 200) : Vec3(6, 1, 200))});
  }
  std::uniform_real_distribution<double> start(-60, 560), angle(-kPi, kPi);
  // Groups of 1 to 9 rays (the grid walks up to 8 of them together), a few
  // degrees or wide apart (some groups of 8 spread over 100°, so that no
  // axis has all of them moving the same way), some exactly along an axis or
  // a diagonal.
  const std::vector<int> group_sizes = {5, 1, 2, 3, 8, 9};
  for (size_t set = 0; set < sets.size(); ++set) {
    const std::vector<Box>& boxes = sets[set];
    BoxGrid grid(boxes);
    int hits = 0;
    for (int f = 0; f < 3000; ++f) {
      const int group = group_sizes[f % group_sizes.size()];
      const int rays = 6 * group - (f % 5 == 1 ? group / 2 : 0);  // some end in a short group
      const double spacing = f % 7 == 0 ? 0.2 : f % 11 == 0 ? 0.25 : 0.05;
      const Vec3 o(start(rng), start(rng), z(rng));
      double heading = angle(rng);
      if (f % 10 == 0) heading = (f / 10 % 8) * 0.25 * kPi - spacing * (group / 2);
      std::vector<Vec3> directions;
      std::vector<double> one;
      for (int j = 0; j < rays; ++j) {
        const double a = heading + spacing * j;
        directions.emplace_back(std::cos(a), std::sin(a), 0.0);
        // One by one (the test above holds that to the brute-force minimum).
        one.push_back(grid.CastHorizontal(o, directions.back(), f % 3 == 0 ? 400.0 : 50.0));
      }
      const double range = f % 3 == 0 ? 400.0 : 50.0;
      std::vector<double> fan(rays);
      grid.CastHorizontalFan(o, directions.data(), rays, group, range, fan.data());
      for (int g = 0; g < rays; g += group) {
        const int end = std::min(g + group, rays);
        const int nearest = FirstNearest(one, g, end);
        ASSERT_EQ(fan[FirstNearest(fan, g, end)], one[nearest])
            << "set " << set << " fan " << f << " group " << g / group;
        ASSERT_EQ(FirstNearest(fan, g, end), nearest)
            << "set " << set << " fan " << f << " group " << g / group;
        hits += one[nearest] < range;
      }
    }
    EXPECT_GT(hits, 3000) << "set " << set;  // the fans do meet boxes
  }
}

TEST(BoxGridTest, AQueryBoxVisitsEveryBoxWhoseFootprintItOverlaps) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> xy(0, 500), size(0.001, 12), reach(0.01, 5);
  std::vector<Box> boxes;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 lo(xy(rng), xy(rng), 0);
    boxes.push_back(Box{lo, lo + Vec3(size(rng), size(rng), 50)});
  }
  BoxGrid grid(boxes);
  std::uniform_real_distribution<double> start(-20, 520);
  int overlapping = 0;
  for (int q = 0; q < 5000; ++q) {
    const Vec3 c(start(rng), start(rng), 25);
    const Vec3 r(reach(rng), reach(rng), 1);
    const Box query{c - r, c + r};
    std::vector<int> visited(boxes.size(), 0);
    EXPECT_FALSE(grid.AnyNear(query, [&](int i) {
      ++visited[i];
      return false;
    }));
    for (size_t i = 0; i < boxes.size(); ++i) ASSERT_LE(visited[i], 1) << "query " << q;
    for (size_t i = 0; i < boxes.size(); ++i) {
      const bool overlaps = (boxes[i].min.head<2>().array() <= query.max.head<2>().array()).all() &&
                            (query.min.head<2>().array() <= boxes[i].max.head<2>().array()).all();
      if (overlaps) {
        ++overlapping;
        ASSERT_EQ(visited[i], 1) << "query " << q << " missed box " << i;
      }
    }
  }
  EXPECT_GT(overlapping, 500);  // the queries do meet boxes
  // The first true visit stops the walk.
  int calls = 0;
  EXPECT_TRUE(grid.AnyNear(Box{{-1e9, -1e9, 0}, {1e9, 1e9, 1}}, [&](int) { return ++calls == 3; }));
  EXPECT_EQ(calls, 3);
}

TEST(BoxGridTest, AnOriginInsideABoxIsAtDistanceZero) {
  const std::vector<Box> boxes = {Box{{10, 10, 0}, {20, 20, 50}}, Box{{40, 10, 0}, {41, 90, 50}}};
  BoxGrid grid(boxes);
  EXPECT_EQ(grid.CastHorizontal({15, 15, 25}, {1, 0, 0}, 50), 0.0);
  EXPECT_EQ(grid.CastHorizontal({30, 50, 25}, {1, 0, 0}, 50), 10.0);
  EXPECT_EQ(grid.CastHorizontal({30, 50, 25}, {-1, 0, 0}, 50), 50.0);
  EXPECT_EQ(grid.CastHorizontal({30, 50, 60}, {1, 0, 0}, 50), 50.0);  // above the boxes
  EXPECT_EQ(grid.CastHorizontal({-500, 15, 25}, {1, 0, 0}, 1000), 510.0);
}

// 4096 boxes that each cover a 10 km volume's whole footprint, thin slabs
// one above another: at the spacing rule's 50 m cells each would be listed
// in 40 000 cells (164 M listings, about 10 GB).
std::vector<Box> FullFootprintSlabs(int count, double side) {
  std::vector<Box> boxes;
  for (int i = 0; i < count; ++i) {
    const double z = 0.05 * i;
    boxes.push_back(Box{Vec3(0, 0, z), Vec3(side, side, z + 0.01)});
  }
  return boxes;
}

TEST(BoxGridTest, APlanCountsTheListingsBeforeAnythingIsBuiltAndCoarsensToItsBudget) {
  const std::vector<Box> slabs = FullFootprintSlabs(4096, 10000.0);
  const BoxGridPlan unbounded = BoxGrid::Plan(slabs, SIZE_MAX);
  EXPECT_EQ(unbounded.cell_m, BoxGrid::kMaxCellM);
  EXPECT_EQ(unbounded.listings, int64_t{4096} * unbounded.nx * unbounded.ny);
  EXPECT_GT(unbounded.bytes, size_t{8} << 30);

  for (size_t budget : {BoxGrid::kDefaultMaxBytes, size_t{1} << 20, size_t{1000}}) {
    const BoxGridPlan plan = BoxGrid::Plan(slabs, budget);
    const BoxGrid grid(slabs, budget);
    EXPECT_EQ(grid.listings(), plan.listings) << budget;
    EXPECT_EQ(grid.cells(), plan.nx * plan.ny) << budget;
    EXPECT_EQ(grid.memory_bytes(), plan.bytes) << budget;
    // Within the budget, or one cell listing each box once when none fits.
    if (plan.nx * plan.ny > 1) {
      EXPECT_LE(plan.bytes, budget);
    } else {
      EXPECT_EQ(plan.listings, 4096);
      EXPECT_GT(BoxGrid::BytesFor(4, 4 * 4096), budget);
    }
    // Coarser cells, the same answers.
    std::mt19937_64 rng(budget);
    std::uniform_real_distribution<double> xy(-100, 10100), z(0, 210), angle(-kPi, kPi);
    for (int r = 0; r < 300; ++r) {
      const Vec3 o(xy(rng), xy(rng), z(rng));
      const double a = angle(rng);
      const Vec3 d(std::cos(a), std::sin(a), 0.0);
      ASSERT_EQ(grid.CastHorizontal(o, d, 400.0), BruteForce(slabs, o, d, 400.0)) << budget;
    }
  }
  // A layout of small boxes is planned as before: the budget never binds.
  std::vector<Box> small;
  for (int i = 0; i < 4096; ++i) {
    const Vec3 lo(37.0 * (i % 64), 41.0 * (i / 64), 0.0);
    small.push_back(Box{lo, lo + Vec3(5, 5, 20)});
  }
  const BoxGridPlan fine = BoxGrid::Plan(small);
  EXPECT_EQ(fine.cell_m, BoxGrid::Plan(small, SIZE_MAX).cell_m);
  EXPECT_LT(fine.bytes, size_t{2} << 20);
}

}  // namespace
}  // namespace auvhunt::geometry
