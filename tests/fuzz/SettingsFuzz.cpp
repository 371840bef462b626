// Fuzz target: the settings of a run (src/config): a TOML config file (Settings::loadToml), then
// `--set KEY=VALUE` overrides (Settings::setAssignment), then RunConfig::from. The input is the
// TOML text, optionally followed by a line "%%set" and one KEY=VALUE a line. Every step may
// refuse its input with a std::exception; a configuration that passes must write a config.toml
// that reads back to the same settings (what `chute run config.toml` and `chute resume` need).
#include <exception>
#include <string>

#include <fmt/format.h>

#include "FuzzSupport.hpp"
#include "config/RunConfig.hpp"
#include "config/Settings.hpp"

namespace {
constexpr std::string_view kSetMarker = "\n%%set\n";

void expectSameSettings(const chute::Settings& a, const chute::Settings& b) {
  using K = chute::SettingSpec::Kind;
  for (const auto& spec : chute::Settings::specs()) {
    const bool numeric = spec.kind == K::Real || spec.kind == K::Integer;
    const bool same = numeric && !a.text(spec.key).empty() ? a.real(spec.key) == b.real(spec.key)
                                                           : a.text(spec.key) == b.text(spec.key);
    if (!same)
      chute::fuzz::broken(fmt::format("setting '{}' = '{}' reads back from config.toml as '{}'",
                                      spec.key, a.text(spec.key), b.text(spec.key)));
  }
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const chute::fuzz::ScratchFile file("config.toml");
  const std::string_view input = chute::fuzz::bytesOf(data, size);
  const std::size_t marker = input.find(kSetMarker);
  const std::string_view toml = input.substr(0, marker);
  chute::Settings settings;
  try {
    settings.loadToml(file.write(toml));
  } catch (const std::exception&) {
    // Refused: the --set lines still run, on the defaults, for their own coverage.
    settings = chute::Settings();
  }
  if (marker != std::string_view::npos) {
    std::string_view rest = input.substr(marker + kSetMarker.size());
    while (!rest.empty()) {
      const std::size_t eol = rest.find('\n');
      const std::string assignment(rest.substr(0, eol));
      rest = eol == std::string_view::npos ? std::string_view() : rest.substr(eol + 1);
      try {
        settings.setAssignment(assignment);
      } catch (const std::exception&) {
      }
    }
  }
  try {
    chute::RunConfig::from(settings);
  } catch (const std::exception&) {
    return 0;
  }
  // The effective configuration, as a run writes it and a checkpoint keeps it.
  const std::string written = settings.toToml();
  chute::Settings back;
  try {
    back.loadTomlText(written, "config.toml");
    chute::RunConfig::from(back);
  } catch (const std::exception& e) {
    chute::fuzz::broken(
        fmt::format("the written config.toml is refused: {}\n{}", e.what(), written));
  }
  expectSameSettings(settings, back);
  return 0;
}
