// The protocol state's binary records, and the reader of the hex text that checkpoints held before.
#include "protocol/TiltProtocolState.hpp"

#include <array>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "io/BinaryArchive.hpp"

namespace chute {

namespace {
constexpr int kStages = 5; // TiltProtocol's Wait ... Done

[[noreturn]] void corrupt() {
  throw std::runtime_error("corrupt protocol state in checkpoint");
}

void writeRow(BinaryWriter& w, const AngleResult& r) {
  w.pod(r.thetaDeg);
  w.pod<std::int32_t>(static_cast<std::int32_t>(r.state));
  w.pod(r.tSteady);
  w.pod(r.ke);
  w.pod(r.keErr);
  w.pod(r.phi);
  w.pod(r.phiErr);
  w.pod<std::int32_t>(r.configurations);
  w.pod(r.keDrift);
  w.pod(r.phiDrift);
}

AngleResult readRow(BinaryReader& r) {
  AngleResult a;
  a.thetaDeg = r.pod<double>();
  a.state = static_cast<AngleState>(r.pod<std::int32_t>());
  a.tSteady = r.pod<double>();
  a.ke = r.pod<double>();
  a.keErr = r.pod<double>();
  a.phi = r.pod<double>();
  a.phiErr = r.pod<double>();
  a.configurations = r.pod<std::int32_t>();
  a.keDrift = r.pod<double>();
  a.phiDrift = r.pod<double>();
  return a;
}

TiltProtocolState fromBinary(const std::string& bytes) {
  BinaryReader r(bytes, "protocol state in checkpoint");
  TiltProtocolState s;
  r.pod<std::array<char, sizeof kTiltStateMagic>>();
  s.stage = r.pod<std::int32_t>();
  if (s.stage < 0 || s.stage >= kStages)
    corrupt();
  s.angleIndex = r.pod<std::uint64_t>();
  s.theta = r.pod<double>();
  s.waited = r.pod<double>();
  r(s.seriesKe);
  r.column(s.seriesPhi, s.seriesKe.size());
  const auto rows = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < rows; ++k)
    s.rows.push_back(readRow(r));
  r(s.averageKe);
  r.column(s.averagePhi, s.averageKe.size());
  if (!r.done())
    corrupt();
  return s;
}

// The text form: hex floats ("%a"), read back exactly by strtod.
double unhex(const std::string& s) {
  return std::strtod(s.c_str(), nullptr);
}

// "N ke phi ke phi ...": the rest of the "series" line.
void readSeries(const std::string& line, TiltProtocolState& s) {
  std::istringstream in(line);
  std::size_t n = 0;
  if (!(in >> n))
    throw std::runtime_error("corrupt protocol state: stationarity series");
  for (std::size_t k = 0; k < n; ++k) {
    std::string a, b;
    if (!(in >> a >> b))
      throw std::runtime_error("corrupt protocol state: stationarity series");
    s.seriesKe.push_back(unhex(a));
    s.seriesPhi.push_back(unhex(b));
  }
}

TiltProtocolState fromText(const std::string& text) {
  std::istringstream in(text);
  TiltProtocolState s;
  std::string word, a, b;
  std::size_t n = 0;
  if (!(in >> word >> s.stage) || word != "stage" || s.stage < 0 || s.stage >= kStages)
    corrupt();
  if (!(in >> word >> s.angleIndex >> a >> b) || word != "angle")
    corrupt();
  s.theta = unhex(a);
  s.waited = unhex(b);
  in >> word;
  if (word != "series")
    corrupt();
  std::string line;
  std::getline(in, line);
  readSeries(line, s);
  // "results": the rows of states written before the window drifts, which stay NaN.
  if (!(in >> word >> n) || (word != "rows" && word != "results"))
    corrupt();
  const bool drifts = word == "rows";
  for (std::size_t k = 0; k < n; ++k) {
    AngleResult r;
    std::string t, ts, ke, kee, phi, phie, ked, phid;
    int st = 0;
    if (!(in >> t >> st >> ts >> ke >> kee >> phi >> phie >> r.configurations))
      corrupt();
    if (drifts) {
      if (!(in >> ked >> phid))
        corrupt();
      r.keDrift = unhex(ked);
      r.phiDrift = unhex(phid);
    }
    r.thetaDeg = unhex(t);
    r.state = static_cast<AngleState>(st);
    r.tSteady = unhex(ts);
    r.ke = unhex(ke);
    r.keErr = unhex(kee);
    r.phi = unhex(phi);
    r.phiErr = unhex(phie);
    s.rows.push_back(r);
  }
  // The samples of an average under way (absent in states written before there were any).
  if (in >> word) {
    std::size_t m = 0;
    if (word != "average" || !(in >> m))
      corrupt();
    for (std::size_t k = 0; k < m; ++k) {
      std::string ke, phi;
      if (!(in >> ke >> phi))
        corrupt();
      s.averageKe.push_back(unhex(ke));
      s.averagePhi.push_back(unhex(phi));
    }
  }
  return s;
}
} // namespace

std::string encodeTiltProtocolState(const TiltProtocolState& s) {
  BinaryWriter w;
  w.pod(kTiltStateMagic);
  w.pod<std::int32_t>(s.stage);
  w.pod<std::uint64_t>(s.angleIndex);
  w.pod(s.theta);
  w.pod(s.waited);
  w.column(s.seriesKe);
  w.column(s.seriesPhi);
  w.pod<std::uint64_t>(s.rows.size());
  for (const AngleResult& r : s.rows)
    writeRow(w, r);
  w.column(s.averageKe);
  w.column(s.averagePhi);
  return w.bytes();
}

TiltProtocolState decodeTiltProtocolState(const std::string& bytes) {
  if (bytes.compare(0, sizeof kTiltStateMagic, kTiltStateMagic, sizeof kTiltStateMagic) == 0)
    return fromBinary(bytes);
  return fromText(bytes);
}

} // namespace chute
