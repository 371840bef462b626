// Test oracle: a deliberately simple DEM step over all N^2/2 pairs, with contact history in a
// map keyed by particle ids. It shares only the contact law with the engine.
#pragma once

#include <cmath>
#include <map>
#include <utility>

#include "model/HertzHistoryForce.hpp"
#include "particles/ParticleStore.hpp"
#include "sim/SimulationParams.hpp"

namespace chute::test {

class BruteForceReference {
public:
  BruteForceReference(const SimulationParams& p, ParticleStore s)
      : p_(p), law_(ContactLaw::from(p.contact, p.dt)), s_(std::move(s)) {
    const double th = p.thetaDeg * kPi / 180.0;
    gx_ = p.gravity * std::sin(th);
    gz_ = -p.gravity * std::cos(th);
    forces(law_.setupPass());
  }

  void step() {
    const double h = 0.5 * p_.dt;
    for (std::size_t k = 0; k < s_.size(); ++k)
      kick(k, h);
    for (std::size_t k = 0; k < s_.size(); ++k) {
      s_.x[k] += p_.dt * s_.vx[k];
      s_.y[k] += p_.dt * s_.vy[k];
      s_.z[k] += p_.dt * s_.vz[k];
    }
    forces(law_);
    for (std::size_t k = 0; k < s_.size(); ++k)
      kick(k, h);
  }

  const ParticleStore& particles() const { return s_; }
  // Touching pairs by (smaller id, larger id).
  std::map<std::pair<int, int>, bool> contacts() const {
    std::map<std::pair<int, int>, bool> c;
    for (const auto& [key, h] : history_)
      if (h.touching > 0)
        c[key] = true;
    return c;
  }

private:
  struct History {
    double sx = 0, sy = 0, sz = 0, touching = 0, plastic = 0;
  };

  void kick(std::size_t k, double h) {
    const double a = h * s_.invMass[k], b = a * kMass / kInertia;
    s_.vx[k] += a * s_.fx[k];
    s_.vy[k] += a * s_.fy[k];
    s_.vz[k] += a * s_.fz[k];
    s_.wx[k] += b * s_.tx[k];
    s_.wy[k] += b * s_.ty[k];
    s_.wz[k] += b * s_.tz[k];
  }

  void forces(const ContactLaw& law) {
    const std::size_t n = s_.size();
    for (std::size_t k = 0; k < n; ++k) {
      const double m = s_.invMass[k] > 0 ? kMass : 0.0;
      s_.fx[k] = m * gx_;
      s_.fy[k] = 0.0;
      s_.fz[k] = m * gz_;
      s_.tx[k] = s_.ty[k] = s_.tz[k] = 0.0;
    }
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) {
        if (s_.id[a] >= s_.id[b] || (s_.invMass[a] == 0 && s_.invMass[b] == 0))
          continue;
        ContactInput in;
        in.dx = p_.box.wrapDx(s_.x[a] - s_.x[b]);
        in.dy = p_.box.wrapDy(s_.y[a] - s_.y[b]);
        in.dz = s_.z[a] - s_.z[b];
        if (in.dx * in.dx + in.dy * in.dy + in.dz * in.dz >= 1.0) {
          history_.erase({s_.id[a], s_.id[b]});
          continue;
        }
        in.vx = s_.vx[a] - s_.vx[b];
        in.vy = s_.vy[a] - s_.vy[b];
        in.vz = s_.vz[a] - s_.vz[b];
        in.wix = s_.wx[a], in.wiy = s_.wy[a], in.wiz = s_.wz[a];
        in.wjx = s_.wx[b], in.wjy = s_.wy[b], in.wjz = s_.wz[b];
        in.meff = 1.0 / (std::max(s_.invMass[a], law.bedInvMass) +
                         std::max(s_.invMass[b], law.bedInvMass));
        History& h = history_[{s_.id[a], s_.id[b]}];
        ContactOutput o;
        evaluateContact(law, in, h.sx, h.sy, h.sz, h.touching, h.plastic, o);
        s_.fx[a] += o.fx, s_.fy[a] += o.fy, s_.fz[a] += o.fz;
        s_.fx[b] -= o.fx, s_.fy[b] -= o.fy, s_.fz[b] -= o.fz;
        s_.tx[a] += o.tx, s_.ty[a] += o.ty, s_.tz[a] += o.tz;
        s_.tx[b] += o.tx, s_.ty[b] += o.ty, s_.tz[b] += o.tz;
      }
    for (std::size_t k = 0; k < n; ++k)
      if (s_.invMass[k] == 0)
        s_.fx[k] = s_.fy[k] = s_.fz[k] = s_.tx[k] = s_.ty[k] = s_.tz[k] = 0.0;
  }

  SimulationParams p_;
  ContactLaw law_;
  ParticleStore s_;
  double gx_ = 0, gz_ = 0;
  std::map<std::pair<int, int>, History> history_;
};

} // namespace chute::test
