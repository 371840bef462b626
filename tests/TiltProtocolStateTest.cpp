// The protocol state a checkpoint carries: the hex text of older checkpoints, read back field by
// field, and the binary form, which round-trips bit for bit.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/RunCheckpoints.hpp"
#include "protocol/TiltProtocol.hpp"
#include "protocol/TiltProtocolState.hpp"

using namespace chute;

namespace {

// The text TiltProtocol::serialize() wrote before the binary form, with the series line of
// StationarityTest::serialize(), copied here so that the test makes old states on its own.
std::string hex(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

std::string oldText(const TiltProtocolState& s) {
  std::ostringstream out;
  out << "stage " << s.stage << "\nangle " << s.angleIndex << " " << hex(s.theta) << " "
      << hex(s.waited) << "\nseries " << s.seriesKe.size();
  char buf[64];
  for (std::size_t k = 0; k < s.seriesKe.size(); ++k) {
    std::snprintf(buf, sizeof buf, " %a %a", s.seriesKe[k], s.seriesPhi[k]);
    out << buf;
  }
  out << "\nrows " << s.rows.size() << "\n";
  for (const auto& r : s.rows)
    out << hex(r.thetaDeg) << " " << static_cast<int>(r.state) << " " << hex(r.tSteady) << " "
        << hex(r.ke) << " " << hex(r.keErr) << " " << hex(r.phi) << " " << hex(r.phiErr) << " "
        << r.configurations << " " << hex(r.keDrift) << " " << hex(r.phiDrift) << "\n";
  out << "average " << s.averageKe.size();
  for (std::size_t k = 0; k < s.averageKe.size(); ++k)
    out << " " << hex(s.averageKe[k]) << " " << hex(s.averagePhi[k]);
  out << "\n";
  return out.str();
}

// The form before the drifts and the average's samples: "results" rows without the two drifts,
// and no "average" line.
std::string oldestText(const TiltProtocolState& s) {
  std::ostringstream out;
  out << "stage " << s.stage << "\nangle " << s.angleIndex << " " << hex(s.theta) << " "
      << hex(s.waited) << "\nseries " << s.seriesKe.size();
  for (std::size_t k = 0; k < s.seriesKe.size(); ++k)
    out << " " << hex(s.seriesKe[k]) << " " << hex(s.seriesPhi[k]);
  out << "\nresults " << s.rows.size() << "\n";
  for (const auto& r : s.rows)
    out << hex(r.thetaDeg) << " " << static_cast<int>(r.state) << " " << hex(r.tSteady) << " "
        << hex(r.ke) << " " << hex(r.keErr) << " " << hex(r.phi) << " " << hex(r.phiErr) << " "
        << r.configurations << "\n";
  return out.str();
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Values that text and binary must both carry exactly: thirds, neighbours of round numbers,
// a subnormal, -0.0, an infinity, and NaN where the protocol puts it (the errors of an unsteady
// row, the drifts of a pile's).
TiltProtocolState sampleState() {
  TiltProtocolState s;
  s.stage = 1; // the average
  s.angleIndex = 9;
  s.theta = 17.0;
  s.waited = 1.0 / 3.0 * 970;
  s.seriesKe = {0.8 / 3.0, std::nextafter(0.25, 1.0), 4.9e-310};
  s.seriesPhi = {0.5812345678901234, -0.0, 0.1 + 0.2};
  AngleResult flowing{.thetaDeg = 26,
                      .state = AngleState::Flowing,
                      .tSteady = 110,
                      .ke = 2.0 / 7.0,
                      .keErr = 1e-3 / 3.0,
                      .phi = 0.57 + 1e-17,
                      .phiErr = 3.3e-5,
                      .configurations = 1000,
                      .keDrift = -0.0123456789,
                      .phiDrift = 2.5e-4 / 3.0};
  AngleResult unsteady{.thetaDeg = 25,
                       .state = AngleState::Unsteady,
                       .tSteady = 2000,
                       .ke = 0.11,
                       .keErr = kNaN,
                       .phi = 0.58,
                       .phiErr = kNaN,
                       .configurations = 0};
  AngleResult stopped{.thetaDeg = 18,
                      .state = AngleState::Stopped,
                      .tSteady = -0.0,
                      .ke = 3e-9,
                      .keErr = std::numeric_limits<double>::infinity(),
                      .phi = 0.6,
                      .phiErr = std::numeric_limits<double>::denorm_min(),
                      .configurations = 5};
  AngleResult pile{.thetaDeg = 0,
                   .state = AngleState::Static,
                   .tSteady = 12,
                   .ke = 1e-9,
                   .keErr = 0,
                   .phi = 0.61,
                   .phiErr = 1e-4,
                   .configurations = 5};
  s.rows = {flowing, unsteady, stopped, pile};
  s.averageKe = {0.3, 1.0 / 3.0, -0.0};
  s.averagePhi = {0.59, std::nextafter(0.59, 0.0), 5e-324};
  return s;
}

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

// Doubles equal bit for bit; a NaN, which text does not carry bit for bit, as any NaN if
// anyNaN.
void expectSame(double got, double want, bool anyNaN, const std::string& what) {
  if (anyNaN && std::isnan(want))
    EXPECT_TRUE(std::isnan(got)) << what;
  else
    EXPECT_EQ(bits(got), bits(want)) << what << ": " << hex(got) << " instead of " << hex(want);
}

void expectSame(const std::vector<double>& got, const std::vector<double>& want, bool anyNaN,
                const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t k = 0; k < want.size(); ++k)
    expectSame(got[k], want[k], anyNaN, what + "[" + std::to_string(k) + "]");
}

void expectSameState(const TiltProtocolState& got, const TiltProtocolState& want, bool anyNaN) {
  EXPECT_EQ(got.stage, want.stage);
  EXPECT_EQ(got.angleIndex, want.angleIndex);
  expectSame(got.theta, want.theta, anyNaN, "theta");
  expectSame(got.waited, want.waited, anyNaN, "waited");
  expectSame(got.seriesKe, want.seriesKe, anyNaN, "series KE");
  expectSame(got.seriesPhi, want.seriesPhi, anyNaN, "series phi");
  ASSERT_EQ(got.rows.size(), want.rows.size());
  for (std::size_t k = 0; k < want.rows.size(); ++k) {
    const AngleResult &g = got.rows[k], &w = want.rows[k];
    const std::string row = "row " + std::to_string(k) + " ";
    expectSame(g.thetaDeg, w.thetaDeg, anyNaN, row + "theta");
    EXPECT_EQ(g.state, w.state) << row;
    expectSame(g.tSteady, w.tSteady, anyNaN, row + "t_steady");
    expectSame(g.ke, w.ke, anyNaN, row + "ke");
    expectSame(g.keErr, w.keErr, anyNaN, row + "ke error");
    expectSame(g.phi, w.phi, anyNaN, row + "phi");
    expectSame(g.phiErr, w.phiErr, anyNaN, row + "phi error");
    EXPECT_EQ(g.configurations, w.configurations) << row;
    expectSame(g.keDrift, w.keDrift, anyNaN, row + "ke drift");
    expectSame(g.phiDrift, w.phiDrift, anyNaN, row + "phi drift");
    EXPECT_TRUE(g.relaxed) << row << "relaxed is not kept";
  }
  expectSame(got.averageKe, want.averageKe, anyNaN, "average KE");
  expectSame(got.averagePhi, want.averagePhi, anyNaN, "average phi");
}

TiltProtocol protocolFor() {
  TiltProtocolParams p;
  p.flowAngles = {26, 25, 24, 23, 22, 21, 20};
  return TiltProtocol(p, BulkRegion{1.0, 1.0});
}

} // namespace

// A checkpoint written before the binary form still loads: every field of the hex text comes
// back as it was, read by itself and through the protocol (whose state then encodes them).
TEST(TiltProtocolState, AnOldTextStateReadsBackFieldByField) {
  const TiltProtocolState want = sampleState();
  const std::string text = oldText(want);
  ASSERT_EQ(text.rfind("stage 1\nangle 9 0x1.1p+4 ", 0), 0u) << text;
  expectSameState(decodeTiltProtocolState(text), want, true);

  TiltProtocol protocol = protocolFor();
  protocol.restore(text);
  ASSERT_EQ(protocol.results().size(), want.rows.size());
  EXPECT_EQ(protocol.results()[1].state, AngleState::Unsteady);
  EXPECT_TRUE(std::isnan(protocol.results()[1].keErr));
  const std::string again = protocol.state();
  ASSERT_EQ(again.compare(0, 8, kTiltStateMagic, 8), 0) << "written in the binary form";
  expectSameState(decodeTiltProtocolState(again), want, true);
}

// Older still: rows without the drifts (which read back NaN), and no average under way.
TEST(TiltProtocolState, AStateFromBeforeTheDriftsAndTheAverageReadsThemAsNaNAndNone) {
  TiltProtocolState want = sampleState();
  want.stage = 0;
  const TiltProtocolState got = decodeTiltProtocolState(oldestText(want));
  for (auto& r : want.rows)
    r.keDrift = r.phiDrift = kNaN;
  want.averageKe.clear();
  want.averagePhi.clear();
  expectSameState(got, want, true);
}

// The binary form keeps every double bit for bit, NaNs (with their sign and payload) and -0.0
// included, and the protocol writes back exactly what it read.
TEST(TiltProtocolState, TheBinaryFormRoundTripsBitForBit) {
  TiltProtocolState want = sampleState();
  want.rows[0].keDrift = std::bit_cast<double>(0xfff800000000beefULL); // -NaN with a payload
  want.rows[3].keErr = -kNaN;
  want.averageKe.push_back(std::bit_cast<double>(0x7ff4000000000001ULL)); // signalling NaN
  want.averagePhi.push_back(-std::numeric_limits<double>::infinity());
  const std::string bytes = encodeTiltProtocolState(want);
  ASSERT_EQ(bytes.compare(0, 8, kTiltStateMagic, 8), 0);
  expectSameState(decodeTiltProtocolState(bytes), want, false);

  TiltProtocol protocol = protocolFor();
  protocol.restore(bytes);
  EXPECT_EQ(protocol.state(), bytes);

  const TiltProtocolState empty;
  expectSameState(decodeTiltProtocolState(encodeTiltProtocolState(empty)), empty, false);
}

// The tag line of a branch sweep's checkpoint is split off at the first newline, whatever bytes
// follow; a serial sweep's untagged binary state is not taken for a tag.
TEST(TiltProtocolState, TheBinaryFormSurvivesTheCheckpointTag) {
  const std::string bytes = encodeTiltProtocolState(sampleState());
  ASSERT_NE(bytes.find('\n', 8), std::string::npos) << "the test wants a newline in the bytes";
  const auto [tag, state] = splitCheckpointTag("branch sweep 3\n" + bytes);
  EXPECT_EQ(tag, "branch sweep 3");
  EXPECT_EQ(state, bytes);
  const auto [none, whole] = splitCheckpointTag(bytes);
  EXPECT_EQ(none, "");
  EXPECT_EQ(whole, bytes);
}

TEST(TiltProtocolState, ACorruptStateIsRefused) {
  const std::string bytes = encodeTiltProtocolState(sampleState());
  EXPECT_THROW(decodeTiltProtocolState(bytes.substr(0, bytes.size() - 1)), std::runtime_error);
  EXPECT_THROW(decodeTiltProtocolState(bytes + "x"), std::runtime_error);
  EXPECT_THROW(decodeTiltProtocolState(bytes.substr(0, 8)), std::runtime_error);
  std::string badStage = bytes;
  badStage[8] = 7;
  EXPECT_THROW(decodeTiltProtocolState(badStage), std::runtime_error);
  EXPECT_THROW(decodeTiltProtocolState("stage 9\n"), std::runtime_error);
  EXPECT_THROW(decodeTiltProtocolState(""), std::runtime_error);
  const std::string text = oldText(sampleState());
  EXPECT_THROW(decodeTiltProtocolState(text.substr(0, text.find("\nrows") + 8)),
               std::runtime_error);
}
