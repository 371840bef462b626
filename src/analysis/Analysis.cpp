// Dispatch of each snapshot to the accumulators of every quantity.
#include "analysis/Analysis.hpp"

#include <algorithm>
#include <exception>

#include "analysis/PileGeometry.hpp"
#include "io/BinaryArchive.hpp"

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
  // The accumulators share nothing but the snapshot they read, so the two costliest, g(r) and
  // S(q), run side by side; each sums in its own fixed order, as it would alone. An exception may
  // not leave a section: it is carried out and rethrown.
  std::exception_ptr failed[2];
#pragma omp parallel sections
  {
#pragma omp section
    try {
      gr_->add(s, g.bulk);
    } catch (...) {
      failed[0] = std::current_exception();
    }
#pragma omp section
    try {
      sq_.add(s, g.bulk);
      contacts_.add(s, g);
      profiles_->add(s, g);
    } catch (...) {
      failed[1] = std::current_exception();
    }
  }
  for (const auto& e : failed)
    if (e)
      std::rethrow_exception(e);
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

namespace {
constexpr std::uint64_t kStateTag = 0x4348555445414e31ULL; // "CHUTEAN1"
}

std::string Analysis::saveState() const {
  BinaryWriter w;
  w.pod(kStateTag);
  w.pod<std::uint64_t>(frames_);
  w.pod(firstStep_);
  w.pod(lastStep_);
  w.pod(firstTime_);
  w.pod(lastTime_);
  w.pod(theta_);
  w.pod(mu_);
  w.pod(box_);
  // visit() only reads through the writer, so the const_casts write nothing.
  const_cast<ContactStatistics&>(contacts_).visit(w);
  const_cast<StructureFactor&>(sq_).visit(w);
  w.pod<std::uint8_t>(frames_ > 0);
  if (frames_ > 0) {
    const_cast<DepthProfiles&>(*profiles_).visit(w);
    const_cast<PairCorrelation&>(*gr_).visit(w);
  }
  return w.bytes();
}

void Analysis::restoreState(const std::string& bytes, const std::string& source) {
  BinaryReader r(bytes, source);
  if (r.pod<std::uint64_t>() != kStateTag)
    throw std::runtime_error(source + ": corrupt checkpoint: not an analysis state");
  frames_ = r.pod<std::uint64_t>();
  firstStep_ = r.pod<std::int64_t>();
  lastStep_ = r.pod<std::int64_t>();
  firstTime_ = r.pod<double>();
  lastTime_ = r.pod<double>();
  theta_ = r.pod<double>();
  mu_ = r.pod<double>();
  box_ = r.pod<PeriodicBox>();
  contacts_.visit(r);
  sq_.visit(r);
  profiles_.reset();
  gr_.reset();
  if (r.pod<std::uint8_t>() != 0) {
    profiles_.emplace(p_, 1.0); // its bins come from the state
    profiles_->visit(r);
    gr_.emplace(p_, box_);
    gr_->visit(r);
  }
  if (!r.done())
    throw std::runtime_error(source + ": corrupt checkpoint: trailing bytes in the analysis state");
  if (!contacts_.consistent() || !sq_.consistent() || (gr_ && !gr_->consistent()) ||
      (profiles_ && !profiles_->consistent()))
    throw std::runtime_error(source +
                             ": corrupt checkpoint: an analysis series has the wrong size");
}

} // namespace chute
