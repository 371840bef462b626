// The one definition of the contact law: Hertz (or Hooke) normal force with Mindlin-style
// tangential spring, shear history and Coulomb truncation (paper Eqs. 1-3).
#pragma once

#include <algorithm>
#include <cmath>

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
  double meff;          // m_i m_j / (m_i + m_j); the mass of the mobile sphere against the bed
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

  static ContactLaw from(const ContactParams& p, double dt) {
    return {p.kn, p.kt,  p.gammaN, p.gammaT, p.mu, dt, p.model == ContactModel::Hertz ? 1.0 : 0.0,
            1.0,  p.kt > 0.0 ? 1.0 / p.kt : 0.0};
  }
  ContactLaw setupPass() const {
    ContactLaw l = *this;
    l.advance = 0.0;
    return l;
  }
};

// Evaluates one pair and advances its shear history (sx, sy, sz) by one step. Written without
// branches on data so that it inlines into a vectorised loop over pairs; the operation order
// follows LAMMPS pair gran/hertz/history so that the two codes agree to round-off.
// touching/plastic are written as 0 or 1. Reads: in, law. Writes: out, s*, touching, plastic.
[[gnu::always_inline]] inline void evaluateContact(const ContactLaw& law, const ContactInput& in, double& sx, double& sy,
                            double& sz, double& touching, double& plastic, ContactOutput& out) {
  const double rsq = in.dx * in.dx + in.dy * in.dy + in.dz * in.dz;
  const double contact = rsq < kDiameter * kDiameter ? 1.0 : 0.0;
  // Everything is computed for every pair and masked by `contact`: no data-dependent branches
  // and no operation that could produce NaN for a non-touching pair.
  const double r = std::sqrt(rsq);
  const double rinv = 1.0 / r;
  const double rsqinv = rinv * rinv;

  // Normal part of the relative velocity of the centres.
  const double vnnr = in.vx * in.dx + in.vy * in.dy + in.vz * in.dz;
  const double vn1 = in.dx * vnnr * rsqinv;
  const double vn2 = in.dy * vnnr * rsqinv;
  const double vn3 = in.dz * vnnr * rsqinv;
  const double vt1 = in.vx - vn1;
  const double vt2 = in.vy - vn2;
  const double vt3 = in.vz - vn3;

  // Rotational contribution to the surface velocity at the contact point.
  const double wr1 = (kRadius * in.wix + kRadius * in.wjx) * rinv;
  const double wr2 = (kRadius * in.wiy + kRadius * in.wjy) * rinv;
  const double wr3 = (kRadius * in.wiz + kRadius * in.wjz) * rinv;

  const double delta = std::max(kDiameter - r, 0.0);
  const double damp = in.meff * law.gammaN * vnnr * rsqinv;
  const double poly = law.hertz > 0.0 ? std::sqrt(delta / kDiameter) : 1.0;
  const double ccel = (law.kn * delta * rinv - damp) * poly; // F_n = ccel * r_ij

  const double vtr1 = vt1 - (in.dz * wr2 - in.dy * wr3);
  const double vtr2 = vt2 - (in.dx * wr3 - in.dz * wr1);
  const double vtr3 = vt3 - (in.dy * wr1 - in.dx * wr2);

  // Integrate the elastic tangential displacement, then project it back into the tangent
  // plane (the rigid-body rotation of the contact).
  const double step = law.advance * law.dt;
  double s1 = contact * (sx + vtr1 * step);
  double s2 = contact * (sy + vtr2 * step);
  double s3 = contact * (sz + vtr3 * step);
  const double shrmag = std::sqrt(s1 * s1 + s2 * s2 + s3 * s3);
  const double rsht = law.advance * (s1 * in.dx + s2 * in.dy + s3 * in.dz) * rsqinv;
  s1 -= rsht * in.dx;
  s2 -= rsht * in.dy;
  s3 -= rsht * in.dz;

  const double gt = in.meff * law.gammaT;
  double fs1 = -poly * (law.kt * s1 + gt * vtr1);
  double fs2 = -poly * (law.kt * s2 + gt * vtr2);
  double fs3 = -poly * (law.kt * s3 + gt * vtr3);

  // Coulomb criterion |F_t| <= mu |F_n|: rescale the spring so that the force sits on the limit.
  const double fs = std::sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
  const double fnLimit = law.mu * std::fabs(ccel * r);
  const double slip = ((fs > fnLimit) & (contact > 0.0)) ? 1.0 : 0.0;
  const double ratio = fnLimit / std::max(fs, 1e-300); // used only where fs > fnLimit >= 0
  const double scale = slip > 0.0 ? (shrmag != 0.0 ? ratio : 0.0) : 1.0;
  const double gtOverKt = gt * law.ktInv;
  const bool respring = (slip > 0.0) & (shrmag != 0.0);
  s1 = respring ? scale * (s1 + gtOverKt * vtr1) - gtOverKt * vtr1 : s1;
  s2 = respring ? scale * (s2 + gtOverKt * vtr2) - gtOverKt * vtr2 : s2;
  s3 = respring ? scale * (s3 + gtOverKt * vtr3) - gtOverKt * vtr3 : s3;
  fs1 *= scale;
  fs2 *= scale;
  fs3 *= scale;

  const bool write = law.advance > 0.0;
  sx = write ? s1 : sx;
  sy = write ? s2 : sy;
  sz = write ? s3 : sz;
  touching = write ? contact : touching;
  plastic = write ? slip : plastic;

  out.fx = contact * (in.dx * ccel + fs1);
  out.fy = contact * (in.dy * ccel + fs2);
  out.fz = contact * (in.dz * ccel + fs3);
  const double tor1 = rinv * (in.dy * fs3 - in.dz * fs2);
  const double tor2 = rinv * (in.dz * fs1 - in.dx * fs3);
  const double tor3 = rinv * (in.dx * fs2 - in.dy * fs1);
  out.tx = -contact * kRadius * tor1;
  out.ty = -contact * kRadius * tor2;
  out.tz = -contact * kRadius * tor3;
}

} // namespace chute
