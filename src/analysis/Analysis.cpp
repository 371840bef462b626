// Dispatch of each snapshot to the accumulators of every quantity.
#include "analysis/Analysis.hpp"

#include <algorithm>

#include "analysis/PileGeometry.hpp"

namespace chute {

Analysis::Analysis(const AnalysisParams& p) : p_(p), contacts_(p), sq_(p) {}

void Analysis::add(const Snapshot& s) {
  const PileGeometry g = pileGeometry(s, p_);
  if (frames_ == 0) {
    firstStep_ = s.step;
    firstTime_ = s.time;
    box_ = s.box;
    double top = g.surface - g.bedTop;
    for (std::size_t k = 0; k < s.size(); ++k)
      if (s.isMobile(k))
        top = std::max(top, s.z[k] - g.bedTop);
    // Room for a flow that dilates; spheres thrown higher fall outside the profiles.
    profiles_.emplace(p_, 1.25 * top + 5.0);
    gr_.emplace(p_, s.box);
  }
  lastStep_ = s.step;
  lastTime_ = s.time;
  theta_ = s.thetaDeg;
  mu_ = s.mu;
  ++frames_;
  contacts_.add(s, g);
  profiles_->add(s, g);
  gr_->add(s, g.bulk);
  sq_.add(s, g.bulk);
}

AnalysisResults Analysis::results() const {
  AnalysisResults r;
  r.params = p_;
  r.frames = frames_;
  r.firstStep = firstStep_;
  r.lastStep = lastStep_;
  r.firstTime = firstTime_;
  r.lastTime = lastTime_;
  r.thetaDeg = theta_;
  r.mu = mu_;
  r.box = box_;
  r.contacts = contacts_.result();
  r.sq = sq_.result();
  if (gr_)
    r.gr = gr_->result();
  if (profiles_)
    r.profiles = profiles_->result();
  return r;
}

} // namespace chute
