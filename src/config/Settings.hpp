// The table of every run setting (key, unit, default, range, meaning) and their validated values.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace chute {

struct SettingSpec {
  enum class Kind { Real, Integer, Choice, Path, Text };
  std::string key;
  Kind kind;
  std::string defaultValue; // text; empty for Path means "none"
  std::string unit;
  std::string help;
  double lo = 0, hi = 0; // allowed range for Real and Integer
  bool loOpen = false;   // lo itself excluded
  std::vector<std::string> choices = {};
  std::string range() const; // human-readable range, for --help and errors
};

// Values are held as validated text, parsed on read. Every error is a std::invalid_argument
// whose message is one line naming the key (and the file, when it came from one).
class Settings {
public:
  Settings(); // all defaults
  static const std::vector<SettingSpec>& specs();
  static const SettingSpec* find(const std::string& key);

  void set(const std::string& key, const std::string& value, const std::string& origin = "");
  void setAssignment(const std::string& keyEqualsValue); // "key=value" from --set
  void loadToml(const std::string& path);
  // The same for TOML text (a checkpoint's copy of config.toml); origin names it in errors.
  void loadTomlText(const std::string& text, const std::string& origin);
  bool isSet(const std::string& key) const { return explicit_.count(key) > 0; }

  double real(const std::string& key) const;
  long long integer(const std::string& key) const;
  std::string text(const std::string& key) const;

  // The effective configuration as a TOML file that `chute run` accepts back.
  std::string toToml() const;
  // --help text: one line a setting.
  static std::string helpTable();

private:
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> explicit_;
};

} // namespace chute
