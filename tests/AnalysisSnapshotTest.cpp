// Snapshots of a running simulation: the force split against the contact law's closed forms,
// the dump round trip, and the guarantee that analysing a run leaves its trajectory unchanged.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "AnalysisTestSupport.hpp"
#include "ScratchFiles.hpp"
#include "TestSystems.hpp"
#include "analysis/Analysis.hpp"
#include "analysis/AnalysisReport.hpp"
#include "io/ContactDumpWriter.hpp"
#include "io/DumpWriter.hpp"
#include "io/SnapshotReader.hpp"
#include "sim/Snapshot.hpp"

using namespace chute;
namespace fs = std::filesystem;

namespace {
// FNV-1a over the bytes of every state column, so that one flipped bit changes the hash.
std::uint64_t stateHash(const Simulation& sim) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) {
      h ^= p[k];
      h *= 1099511628211ull;
    }
  };
  const auto& p = sim.particles();
  for (const auto* c : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy,
                        &p.fz, &p.tx, &p.ty, &p.tz})
    mix(c->data(), c->size() * sizeof(double));
  mix(p.id.data(), p.id.size() * sizeof(std::int32_t));
  const auto& hist = sim.history();
  for (const auto* c : {&hist.sx, &hist.sy, &hist.sz, &hist.touching, &hist.plastic})
    mix(c->data(), c->size() * sizeof(double));
  mix(sim.pairs().i.data(), sim.pairs().i.size() * sizeof(std::uint32_t));
  mix(sim.pairs().j.data(), sim.pairs().j.size() * sizeof(std::uint32_t));
  return h;
}

fs::path scratch(const std::string& name) {
  const fs::path p = chute::test::freshPath("chute_analysis_", name);
  fs::create_directories(p);
  return p;
}
} // namespace

TEST(AnalysisSnapshot, SplitsPairForcesIntoHertzNormalAndSpringTangentialParts) {
  analysis_test::SerialThreads serial;
  // Without viscous damping the contact law reduces to closed forms: |F_n| = k_n delta^{3/2}
  // and |F_t| = k_t sqrt(delta) |s| with the stored (already truncated) shear s.
  SimulationParams p = test::isolatedParams();
  p.box.lx = p.box.ly = 60.0;
  p.contact.gammaN = 0;
  Simulation sim(p, test::gasCluster(343, 7.6, 11, 2.0));
  int checked = 0, plastic = 0, sheared = 0;
  for (int round = 0; round < 6; ++round) {
    sim.run(300);
    const Snapshot s = takeSnapshot(sim);
    std::map<std::pair<std::int32_t, std::int32_t>, const SnapshotContact*> byIds;
    for (const auto& c : s.contacts)
      byIds[{s.id[c.a], s.id[c.b]}] = &c;
    const auto& q = sim.particles();
    const auto& l = sim.pairs();
    std::size_t touching = 0;
    for (std::size_t k = 0; k < l.size(); ++k) {
      const double dx = q.x[l.i[k]] - q.x[l.j[k]], dy = q.y[l.i[k]] - q.y[l.j[k]],
                   dz = q.z[l.i[k]] - q.z[l.j[k]];
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      if (r >= 1.0)
        continue;
      ++touching;
      const std::int32_t a = q.id[l.i[k]], b = q.id[l.j[k]];
      const auto it = byIds.find({std::min(a, b), std::max(a, b)});
      ASSERT_NE(it, byIds.end()) << "touching pair missing from the snapshot";
      const SnapshotContact& c = *it->second;
      const double delta = 1.0 - r;
      const double fn = p.contact.kn * std::pow(delta, 1.5);
      EXPECT_NEAR(c.normalForce(), fn, 1e-9 * fn);
      EXPECT_NEAR(c.overlap, delta, 1e-12);
      // Orientation: the branch vector points from the larger id to the smaller one.
      const double sign = a < b ? 1.0 : -1.0;
      EXPECT_NEAR(c.bx, sign * dx, 1e-12);
      EXPECT_NEAR(c.bz, sign * dz, 1e-12);
      const double n[3] = {c.bx / r, c.by / r, c.bz / r};
      EXPECT_NEAR(c.ftx * n[0] + c.fty * n[1] + c.ftz * n[2], 0.0, 1e-9 * fn) << "F_t in plane";
      const double fnCross = std::hypot(c.fny * n[2] - c.fnz * n[1], c.fnz * n[0] - c.fnx * n[2],
                                        c.fnx * n[1] - c.fny * n[0]);
      EXPECT_LT(fnCross, 1e-9 * fn) << "F_n along the branch";
      const auto& h = sim.history();
      const double shear = std::sqrt(h.sx[k] * h.sx[k] + h.sy[k] * h.sy[k] + h.sz[k] * h.sz[k]);
      const double ft = p.contact.kt * std::sqrt(delta) * shear;
      EXPECT_NEAR(c.tangentialForce(), ft, 1e-9 * fn);
      EXPECT_EQ(c.plastic, h.plastic[k] > 0);
      if (c.plastic) {
        EXPECT_NEAR(c.tangentialForce() / (p.contact.mu * c.normalForce()), 1.0, 1e-9);
        ++plastic;
      } else if (ft > 0) {
        EXPECT_LT(c.tangentialForce(), p.contact.mu * fn * (1 + 1e-12));
        ++sheared;
      }
      ++checked;
    }
    EXPECT_EQ(touching, s.contacts.size());
  }
  EXPECT_GT(checked, 50);
  EXPECT_GT(plastic, 5) << "the test must see sliding contacts";
  EXPECT_GT(sheared, 5) << "and sticking ones";
}

TEST(AnalysisSnapshot, AnalysingBetweenStepsLeavesTheTrajectoryBitForBitUnchanged) {
  analysis_test::SerialThreads serial;
  Simulation plain = test::densePile();
  Simulation analysed = test::densePile();
  ASSERT_EQ(stateHash(plain), stateHash(analysed));
  const fs::path dir = scratch("trajectory");
  DumpWriter dump((dir / "dump.lammpstrj").string());
  ContactDumpWriter contacts((dir / "dump.contacts").string());
  Analysis analysis;
  for (int k = 0; k < 20; ++k) {
    plain.run(100);
    analysed.run(100);
    const Snapshot s = takeSnapshot(analysed);
    analysis.add(s);
    contacts.write(s);
    dump.write(analysed.stepCount(), analysed.particles(), analysed.params().box);
  }
  (void)analysis.results();
  EXPECT_GT(analysis.results().contacts.contactsPerFrame.value, 100);
  EXPECT_EQ(stateHash(plain), stateHash(analysed));
  // The hash does see a difference of one step.
  analysed.step();
  EXPECT_NE(stateHash(plain), stateHash(analysed));
}

// A checkpoint inside an average carries the analysis so far: saving after some frames and
// restoring into a fresh Analysis, then adding the rest, writes the same files, byte for byte,
// as one Analysis that saw every frame. A state that is not one is refused.
TEST(AnalysisSnapshot, ASavedAnalysisStateContinuesLikeAnUninterruptedOne) {
  analysis_test::SerialThreads serial;
  Simulation sim = test::densePile();
  sim.setTheta(22.0);
  std::vector<Snapshot> frames;
  for (int k = 0; k < 12; ++k) {
    sim.run(50);
    frames.push_back(takeSnapshot(sim));
  }
  Analysis whole, first;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    whole.add(frames[k]);
    if (k < 5)
      first.add(frames[k]);
  }
  Analysis resumed;
  resumed.restoreState(first.saveState(), "test state");
  EXPECT_EQ(resumed.frames(), 5u);
  for (std::size_t k = 5; k < frames.size(); ++k)
    resumed.add(frames[k]);
  const fs::path a = scratch("state_whole"), b = scratch("state_resumed");
  fs::create_directories(a);
  fs::create_directories(b);
  const auto files = writeAnalysisReport(a.string(), whole.results(), {{"mode", "test"}});
  writeAnalysisReport(b.string(), resumed.results(), {{"mode", "test"}});
  ASSERT_GE(files.size(), 8u);
  for (const auto& f : files)
    EXPECT_TRUE(test::slurp(a / f) == test::slurp(b / f)) << f << " differs after save and restore";
  EXPECT_GT(whole.results().contacts.contactsPerFrame.value, 100);

  Analysis other;
  EXPECT_THROW(other.restoreState("not a state", "x.chk"), std::runtime_error);
  std::string cut = first.saveState();
  cut.resize(cut.size() / 2);
  EXPECT_THROW(other.restoreState(cut, "x.chk"), std::runtime_error);
}

TEST(AnalysisSnapshot, DumpFramesReadBackIntoTheSameSnapshot) {
  analysis_test::SerialThreads serial;
  const Simulation& pile = test::densePile();
  const Snapshot s = takeSnapshot(pile);
  const fs::path dir = scratch("roundtrip");
  {
    DumpWriter dump((dir / "dump.lammpstrj").string());
    ContactDumpWriter contacts((dir / "dump.contacts").string());
    dump.write(s.step - 5, pile.particles(), pile.params().box); // a frame with no contacts
    dump.write(s.step, pile.particles(), pile.params().box);
    contacts.write(s);
  }
  SnapshotMeta meta{pile.params().dt, pile.params().thetaDeg, pile.params().contact.mu, 1.0};
  SnapshotReader reader((dir / "dump.lammpstrj").string(), (dir / "dump.contacts").string(), meta);
  Snapshot back;
  ASSERT_TRUE(reader.next(back));
  EXPECT_EQ(back.step, s.step);
  EXPECT_NEAR(back.time, s.time, 1e-12);
  ASSERT_EQ(back.size(), s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_EQ(back.id[k], s.id[k]);
    EXPECT_EQ(back.type[k], s.type[k]);
    EXPECT_NEAR(back.z[k], s.z[k], 1e-7);
    EXPECT_NEAR(back.vx[k], s.vx[k], 1e-5 * (1 + std::fabs(s.vx[k])));
  }
  ASSERT_EQ(back.contacts.size(), s.contacts.size());
  for (std::size_t k = 0; k < s.contacts.size(); ++k) {
    const auto &u = s.contacts[k], &v = back.contacts[k];
    EXPECT_EQ(u.a, v.a);
    EXPECT_EQ(u.b, v.b);
    EXPECT_EQ(u.plastic, v.plastic);
    EXPECT_NEAR(v.normalForce(), u.normalForce(), 1e-9 * std::fabs(u.normalForce()) + 1e-12);
    EXPECT_NEAR(v.tangentialForce(), u.tangentialForce(),
                1e-9 * std::fabs(u.normalForce()) + 1e-12);
    EXPECT_NEAR(v.overlap, u.overlap, 1e-9 * u.overlap);
  }
  EXPECT_FALSE(reader.next(back)) << "clean end of the contact dump";
}

TEST(AnalysisSnapshot, TruncatedOrCorruptDumpsAreReportedWithFileAndLine) {
  analysis_test::SerialThreads serial;
  const Simulation& pile = test::densePile();
  const Snapshot s = takeSnapshot(pile);
  const fs::path dir = scratch("truncated");
  {
    DumpWriter dump((dir / "dump.lammpstrj").string());
    ContactDumpWriter contacts((dir / "dump.contacts").string());
    dump.write(s.step, pile.particles(), pile.params().box);
    contacts.write(s);
  }
  const SnapshotMeta meta;
  auto message = [&](const fs::path& particles, const fs::path& contacts) {
    try {
      SnapshotReader reader(particles.string(), contacts.string(), meta);
      Snapshot out;
      while (reader.next(out)) {
      }
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ASSERT_EQ(message(dir / "dump.lammpstrj", dir / "dump.contacts"), "");

  // Cut the contact file in the middle of its rows.
  const auto size = fs::file_size(dir / "dump.contacts");
  fs::copy_file(dir / "dump.contacts", dir / "cut.contacts");
  fs::resize_file(dir / "cut.contacts", size / 2);
  std::string m = message(dir / "dump.lammpstrj", dir / "cut.contacts");
  EXPECT_NE(m.find("cut.contacts:"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << "one line";

  // A number replaced by text in the particle dump.
  std::ifstream in(dir / "dump.lammpstrj");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto pos = text.find('\n', text.find("ITEM: ATOMS") + 1) + 1;
  text.replace(pos, text.find(' ', pos) - pos, "x1");
  std::ofstream((dir / "bad.lammpstrj").string()) << text;
  m = message(dir / "bad.lammpstrj", dir / "dump.contacts");
  EXPECT_NE(m.find("bad.lammpstrj:10:"), std::string::npos) << m;

  // A contact frame without the particle frame of its step.
  {
    DumpWriter other((dir / "other.lammpstrj").string());
    other.write(s.step + 1, pile.particles(), pile.params().box);
  }
  m = message(dir / "other.lammpstrj", dir / "dump.contacts");
  EXPECT_NE(m.find("other.lammpstrj"), std::string::npos) << m;
  EXPECT_NE(m.find(std::to_string(s.step)), std::string::npos) << m;
}
