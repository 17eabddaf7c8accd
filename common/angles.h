// Angle and unit helpers shared by every module.
#ifndef AUVHUNT_COMMON_ANGLES_H_
#define AUVHUNT_COMMON_ANGLES_H_

#include <cmath>

namespace auvhunt {

inline constexpr double kPi = 3.14159265358979323846;
// One knot in metres per second.
inline constexpr double kKnot = 0.514444;

inline constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
inline constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

// Wraps an angle to (-pi, pi].
inline double WrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace auvhunt

#endif  // AUVHUNT_COMMON_ANGLES_H_
