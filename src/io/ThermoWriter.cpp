// CSV columns: step,t,theta,ke_trans,ke_rot,phi_bulk,vx_mean,surface,contacts,rebuilds,steps_per_s
#include "io/ThermoWriter.hpp"
#include "io/WriteFailure.hpp"

#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace chute {

const char* ThermoWriter::header() {
  return "step,t,theta,ke_trans,ke_rot,phi_bulk,vx_mean,surface,contacts,rebuilds,steps_per_s";
}

namespace {
// A run resumed in a folder carried without its thermo table starts a new one, with its header.
bool emptyOrMissing(const std::string& path) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  return ec || bytes == 0;
}
} // namespace

ThermoWriter::ThermoWriter(const std::string& path, bool append) : path_(path) {
  const bool fresh = !append || emptyOrMissing(path);
  out_.open(path, append ? std::ios::app : std::ios::trunc);
  if (!out_)
    throw std::runtime_error("cannot open thermo file " + path);
  if (fresh)
    out_ << header() << "\n";
}

void ThermoWriter::write(const ThermoRow& r) {
  out_ << fmt::format("{},{:.6f},{:.4f},{:.8g},{:.8g},{:.6f},{:.8g},{:.6f},{},{},{:.1f}\n", r.step,
                      r.time, r.thetaDeg, r.obs.keTrans, r.obs.keRot, r.obs.phiBulk, r.obs.meanVx,
                      r.obs.surface, r.obs.contacts, r.rebuilds, r.stepsPerSecond);
  out_.flush();
  if (!out_)
    throwWriteFailure(path_);
}

} // namespace chute
