// Physical parameters of the grain-grain contact law (paper Eqs. 2-3), in units of m, d, g.
#pragma once

namespace chute {

enum class ContactModel { Hertz, Hooke };

struct ContactParams {
  ContactModel model = ContactModel::Hertz;
  double kn = 2.0e5;             // normal stiffness, m g / d
  double kt = 2.0 / 7.0 * 2.0e5; // tangential stiffness, m g / d
  double gammaN = 50.0;          // normal viscoelastic damping, sqrt(g/d)
  double gammaT = 0.0;           // tangential viscoelastic damping, sqrt(g/d)
  double mu = 0.5;               // local Coulomb friction coefficient
  // The inverse mass a frozen bed sphere has in the damping terms: 1/m gives the paper's m/2 in
  // every contact (Eqs. 2-3, the bed of spheres of mass m); 0 makes the bed infinitely heavy, so
  // m_eff = m against it (LAMMPS's fix freeze).
  double bedInvMass = 1.0;
};

} // namespace chute
