// Reduced units of the whole code: lengths in d, masses in m, accelerations in g, times in tau =
// sqrt(d/g).
#pragma once

namespace chute {

// Every sphere has diameter d = 1 and (if mobile) mass m = 1; the bed spheres are frozen,
// which the code expresses as an inverse mass of zero.
inline constexpr double kDiameter = 1.0;
inline constexpr double kRadius = 0.5 * kDiameter;
inline constexpr double kMass = 1.0;
// Solid sphere: I = m d^2 / 10 (= 2/5 m R^2, as in LAMMPS fix nve/sphere).
inline constexpr double kInertia = 0.1 * kMass * kDiameter * kDiameter;
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kSphereVolume = kPi / 6.0 * kDiameter * kDiameter * kDiameter;

} // namespace chute
