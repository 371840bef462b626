// The one definition of the contact law: Hertz (or Hooke) normal force with Mindlin-style
// tangential spring, shear history and Coulomb truncation (paper Eqs. 1-3), between two spheres
// and, without friction, between a sphere and the plate under the bed.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/ContactParams.hpp"
#include "model/Units.hpp"

namespace chute {

// What one contact evaluation needs. Positions and velocities are those of sphere i minus those
// of sphere j, with d = r_i - r_j already wrapped to the nearest periodic image.
struct ContactInput {
  double dx, dy, dz;    // r_ij = r_i - r_j
  double vx, vy, vz;    // v_i - v_j
  double wix, wiy, wiz; // spin of i
  double wjx, wjy, wjz; // spin of j
  double meff;          // m_i m_j / (m_i + m_j), a bed sphere's mass as ContactLaw::bedInvMass says
};

// Force on i (j receives the opposite) and the torque on each sphere. For equal radii the
// tangential force acts at one radius from both centres, so both spheres receive the same torque.
struct ContactOutput {
  double fx, fy, fz;
  double tx, ty, tz;
};

// Contact law constants with the time step folded in, so the kernel reads no structs of options.
struct ContactLaw {
  double kn, kt, gammaN, gammaT, mu, dt;
  double hertz; // 1 for Hertz (prefactor sqrt(delta/d)), 0 for Hooke (prefactor 1)
  // 1 in a time step. 0 in a setup pass: forces from the stored history, which is left exactly
  // as it was (so that a rebuilt or resumed state continues bit for bit).
  double advance = 1.0;
  double ktInv = 0.0; // 1/k_t, or 0 without a tangential spring
  // The least inverse mass a sphere has in m_eff = 1 / (1/m_i + 1/m_j): 1/m, the paper's m/2
  // also against the bed, or 0, the bed infinitely heavy (ContactParams::bedInvMass).
  double bedInvMass = 1.0;

  static ContactLaw from(const ContactParams& p, double dt) {
    ContactLaw l{
        p.kn, p.kt, p.gammaN, p.gammaT, p.mu, dt, p.model == ContactModel::Hertz ? 1.0 : 0.0};
    l.ktInv = p.kt > 0.0 ? 1.0 / p.kt : 0.0;
    l.bedInvMass = p.bedInvMass;
    return l;
  }
  ContactLaw setupPass() const {
    ContactLaw l = *this;
    l.advance = 0.0;
    return l;
  }
};

// The state a contact evaluation leaves for the next step: the tangential spring, whether the
// pair touches, and whether it sits on the Coulomb limit (plastic), each 0 or 1.
struct ContactState {
  double sx, sy, sz;
  double touching, plastic;
};

// Evaluates one pair from its spring (sx, sy, sz) and gives the forces and the pair's next
// state. Written without branches on data so that it inlines into a vectorised loop over pairs;
// the operation order follows LAMMPS pair gran/hertz/history so that the two codes agree to
// round-off. In a setup pass (law.advance = 0) the spring is neither advanced nor projected.
// Real = float is the mixed-precision variant (separations are formed in double by the caller,
// the law runs in float); it is benchmarked only, not used by the program.
template <class Real>
[[gnu::always_inline]] inline void contactForce(const ContactLaw& law, const ContactInput& in,
                                                double sx, double sy, double sz, ContactOutput& out,
                                                ContactState& next) {
  const Real dx = static_cast<Real>(in.dx), dy = static_cast<Real>(in.dy),
             dz = static_cast<Real>(in.dz);
  const Real ivx = static_cast<Real>(in.vx), ivy = static_cast<Real>(in.vy),
             ivz = static_cast<Real>(in.vz);
  const Real wix = static_cast<Real>(in.wix), wiy = static_cast<Real>(in.wiy),
             wiz = static_cast<Real>(in.wiz);
  const Real wjx = static_cast<Real>(in.wjx), wjy = static_cast<Real>(in.wjy),
             wjz = static_cast<Real>(in.wjz);
  const Real meff = static_cast<Real>(in.meff);
  const Real kn = static_cast<Real>(law.kn), kt = static_cast<Real>(law.kt);
  const Real gammaN = static_cast<Real>(law.gammaN), gammaT = static_cast<Real>(law.gammaT);
  const Real mu = static_cast<Real>(law.mu), dt = static_cast<Real>(law.dt);
  const Real advance = static_cast<Real>(law.advance), ktInv = static_cast<Real>(law.ktInv);
  const Real diameter = static_cast<Real>(kDiameter), radius = static_cast<Real>(kRadius);
  const Real rsq = dx * dx + dy * dy + dz * dz;
  const Real contact = rsq < diameter * diameter ? Real(1) : Real(0);
  // Everything is computed for every pair and masked by `contact`: no data-dependent branches
  // and no operation that could produce NaN for a non-touching pair.
  const Real r = std::sqrt(rsq);
  const Real rinv = Real(1) / r;
  const Real rsqinv = rinv * rinv;

  // Normal part of the relative velocity of the centres.
  const Real vnnr = ivx * dx + ivy * dy + ivz * dz;
  const Real vn1 = dx * vnnr * rsqinv;
  const Real vn2 = dy * vnnr * rsqinv;
  const Real vn3 = dz * vnnr * rsqinv;
  const Real vt1 = ivx - vn1;
  const Real vt2 = ivy - vn2;
  const Real vt3 = ivz - vn3;

  // Rotational contribution to the surface velocity at the contact point.
  const Real wr1 = (radius * wix + radius * wjx) * rinv;
  const Real wr2 = (radius * wiy + radius * wjy) * rinv;
  const Real wr3 = (radius * wiz + radius * wjz) * rinv;

  const Real delta = std::max(diameter - r, Real(0));
  const Real damp = meff * gammaN * vnnr * rsqinv;
  const Real poly = law.hertz > 0.0 ? std::sqrt(delta / diameter) : Real(1);
  const Real ccel = (kn * delta * rinv - damp) * poly; // F_n = ccel * r_ij

  const Real vtr1 = vt1 - (dz * wr2 - dy * wr3);
  const Real vtr2 = vt2 - (dx * wr3 - dz * wr1);
  const Real vtr3 = vt3 - (dy * wr1 - dx * wr2);

  // Integrate the elastic tangential displacement, then project it back into the tangent
  // plane (the rigid-body rotation of the contact).
  const Real step = advance * dt;
  Real s1 = contact * (static_cast<Real>(sx) + vtr1 * step);
  Real s2 = contact * (static_cast<Real>(sy) + vtr2 * step);
  Real s3 = contact * (static_cast<Real>(sz) + vtr3 * step);
  // Only whether the spring is stretched at all matters, so its squared length will do.
  const Real shrsq = s1 * s1 + s2 * s2 + s3 * s3;
  const Real rsht = advance * (s1 * dx + s2 * dy + s3 * dz) * rsqinv;
  s1 -= rsht * dx;
  s2 -= rsht * dy;
  s3 -= rsht * dz;

  const Real gt = meff * gammaT;
  Real fs1 = -poly * (kt * s1 + gt * vtr1);
  Real fs2 = -poly * (kt * s2 + gt * vtr2);
  Real fs3 = -poly * (kt * s3 + gt * vtr3);

  // Coulomb criterion |F_t| <= mu |F_n|: rescale the spring so that the force sits on the limit.
  const Real fs = std::sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
  const Real fnLimit = mu * std::fabs(ccel * r);
  const Real slip = ((fs > fnLimit) & (contact > Real(0))) ? Real(1) : Real(0);
  // Used only where fs > fnLimit >= 0.
  const Real ratio = fnLimit / std::max(fs, std::numeric_limits<Real>::min());
  const Real scale = slip > Real(0) ? (shrsq != Real(0) ? ratio : Real(0)) : Real(1);
  const Real gtOverKt = gt * ktInv;
  const bool respring = (slip > Real(0)) & (shrsq != Real(0));
  s1 = respring ? scale * (s1 + gtOverKt * vtr1) - gtOverKt * vtr1 : s1;
  s2 = respring ? scale * (s2 + gtOverKt * vtr2) - gtOverKt * vtr2 : s2;
  s3 = respring ? scale * (s3 + gtOverKt * vtr3) - gtOverKt * vtr3 : s3;
  fs1 *= scale;
  fs2 *= scale;
  fs3 *= scale;

  next.sx = s1;
  next.sy = s2;
  next.sz = s3;
  next.touching = contact;
  next.plastic = slip;

  out.fx = contact * (dx * ccel + fs1);
  out.fy = contact * (dy * ccel + fs2);
  out.fz = contact * (dz * ccel + fs3);
  const Real tor1 = rinv * (dy * fs3 - dz * fs2);
  const Real tor2 = rinv * (dz * fs1 - dx * fs3);
  const Real tor3 = rinv * (dx * fs2 - dy * fs1);
  out.tx = -contact * radius * tor1;
  out.ty = -contact * radius * tor2;
  out.tz = -contact * radius * tor3;
}

// The same, with the pair's stored state updated in place: advanced in a time step, left exactly
// as it was in a setup pass. Reads: in, law, s*. Writes: out, and in a step s*, touching, plastic.
template <class Real>
[[gnu::always_inline]] inline void
evaluateContactAs(const ContactLaw& law, const ContactInput& in, double& sx, double& sy, double& sz,
                  double& touching, double& plastic, ContactOutput& out) {
  ContactState next;
  contactForce<Real>(law, in, sx, sy, sz, out, next);
  const bool write = law.advance > 0.0;
  sx = write ? next.sx : sx;
  sy = write ? next.sy : sy;
  sz = write ? next.sz : sz;
  touching = write ? next.touching : touching;
  plastic = write ? next.plastic : plastic;
}

// The plate under the bed: the same law for a sphere against a flat, frictionless plane, the
// limit of a contact with a sphere of infinite radius and mass (LAMMPS fix wall/gran with
// xmu = 0). A mobile sphere whose centre is `depth` below the plate's level overlaps it by depth
// and feels F_z = P (k_n depth - gamma_n m v_z), with P = sqrt(2 depth / d) for Hertz (R_eff =
// d/2 against d/4 between two spheres) and 1 for Hooke; 0 when depth <= 0. The damping is what
// lets a sphere that carries a load at the plate come to rest: reflecting it off the plane
// (z -> 2 z_plate - z) gains energy at every bounce, and kept such a sphere of the full run's
// pile at 0 deg moving at 0.05-0.09 sqrt(gd) under the global damping (README; tests Plate.*).
[[gnu::always_inline]] inline double plateForce(const ContactLaw& law, double depth, double vz) {
  const double delta = std::max(depth, 0.0); // also for depth = -inf: no plate
  const double touching = depth > 0.0 ? 1.0 : 0.0;
  const double poly = law.hertz > 0.0 ? std::sqrt(2.0 * delta / kDiameter) : 1.0;
  return touching * poly * (law.kn * delta - law.gammaN * kMass * vz);
}

[[gnu::always_inline]] inline void evaluateContact(const ContactLaw& law, const ContactInput& in,
                                                   double& sx, double& sy, double& sz,
                                                   double& touching, double& plastic,
                                                   ContactOutput& out) {
  evaluateContactAs<double>(law, in, sx, sy, sz, touching, plastic, out);
}

} // namespace chute
