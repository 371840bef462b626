// Setting definitions with the paper's defaults, parsing and validation.
#include "config/Settings.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>
#include <toml++/toml.h>

namespace chute {

namespace {
using K = SettingSpec::Kind;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxBoxSide = 2097152.0; // 2^21

std::vector<SettingSpec> makeSpecs() {
  return {
      {"n", K::Integer, "8000", "spheres", "number of mobile spheres", 1, 1e8},
      // At most 2^21 d: the cell list's Morton codes hold 21 bits a direction.
      {"lx", K::Real, "20", "d", "box length along the flow (periodic)", 0, kMaxBoxSide, true},
      {"ly", K::Real, "10", "d", "box width across the flow (periodic)", 0, kMaxBoxSide, true},
      {"theta", K::Real, "24", "degrees", "tilt angle of the bed", 0, 90},
      {"time", K::Real, "30", "tau", "simulated time of the run", 0, kInf},
      {"dt", K::Real, "1e-4", "tau", "time step", 0, 1, true},
      {"law",
       K::Choice,
       "hertz",
       "",
       "contact law: hertz (paper) or hooke (no sqrt(delta/d))",
       0,
       0,
       false,
       {"hertz", "hooke"}},
      {"kn", K::Real, "2e5", "m g/d", "normal stiffness k_n", 0, kInf, true},
      {"kt", K::Real, "", "m g/d", "tangential stiffness k_t (default 2/7 k_n)", 0, kInf},
      {"gamma_n", K::Real, "50", "sqrt(g/d)", "normal viscoelastic damping", 0, kInf},
      {"gamma_t", K::Real, "0", "sqrt(g/d)", "tangential viscoelastic damping", 0, kInf},
      {"mu", K::Real, "0.5", "", "local Coulomb friction coefficient", 0, kInf},
      {"bed_damping_mass",
       K::Choice,
       "half",
       "",
       "mass in the damping of a contact with a bed sphere: half (m/2 as in every contact, the "
       "paper's Eqs. 2-3 with bed spheres of mass m) or mobile (m: the bed infinitely heavy, as "
       "LAMMPS's fix freeze makes it)",
       0,
       0,
       false,
       {"half", "mobile"}},
      {"damping", K::Real, "0", "sqrt(g/d)", "global viscous damping of mobile spheres", 0, kInf},
      {"skin", K::Real, "0.1", "d", "Verlet list skin", 0, 1, true},
      {"reorder_every", K::Integer, "1", "rebuilds",
       "reorder the particles into the cell order at every k-th neighbour rebuild", 1, 1.0e6},
      {"cell_order",
       K::Choice,
       "rows",
       "",
       "order of the cells in memory at a reorder: morton (Z-order curve) or rows (row-major: x "
       "fastest, then y, then z)",
       0,
       0,
       false,
       {"morton", "rows"}},
      {"kernel",
       K::Choice,
       "blocked",
       "",
       "contact-force kernel: blocked (production) or reference (the plain serial test oracle: "
       "slower, the same physics to round-off)",
       0,
       0,
       false,
       {"blocked", "reference"}},
      {"seed", K::Integer, "1", "", "seed of the one random generator", 0, 9.0e15},
      {"bed_thickness", K::Real, "1.2", "d", "thickness of the rough frozen bed", 0, 20, true},
      {"bed_phi", K::Real, "0.6", "", "packing fraction the bed is cut from", 0.05, 0.64},
      {"init", K::Path, "", "",
       "LAMMPS data file (type 2 = frozen bed; contacts start without history) or chute "
       "checkpoint to start from (its exact state, contact history included, under this run's "
       "settings, not the checkpoint's; the clock starts at 0); the file's spheres and box "
       "replace n, lx, ly, seed, bed_*"},
      {"thermo_every", K::Real, "0.1", "tau", "interval of thermo.csv rows", 0, kInf, true},
      {"dump_every", K::Real, "5", "tau", "interval of dump frames (0 = final only)", 0, kInf},
      {"bulk_bottom", K::Real, "4", "d", "bulk region starts this far above the bed top", 0, kInf},
      {"bulk_top", K::Real, "4", "d", "bulk region ends this far below the free surface", 0, kInf},
      // Analysis pass (src/analysis): sampling during the run.
      {"checkpoint_every", K::Real, "10", "tau", "interval of exact checkpoints (0 = off)", 0,
       kInf},
      {"sweep_angles", K::Text, "26,25,24,23,22,21,20", "degrees",
       "sweep: descending flowing angles (the first erases the construction history)"},
      {"sweep_below_step", K::Real, "0.5", "degrees",
       "sweep: step below the last listed angle (the paper's theta_r ~ 19.4: half a degree "
       "brackets "
       "it to 0.5)",
       0, 90, true},
      {"sweep_min_angle", K::Real, "10", "degrees", "sweep: lowest angle tried for arrest", 0, 90},
      {"steady_block", K::Real, "10", "tau", "sweep: block of the stationarity series", 0, kInf,
       true},
      {"steady_test",
       K::Choice,
       "correlated",
       "",
       "sweep: stationarity test: trend (the fitted slope of the last steady_blocks) or "
       "correlated (MSER transient, autocorrelation-corrected trend and errors; docs/protocol.md)",
       0,
       0,
       false,
       {"trend", "correlated"}},
      {"steady_min_blocks", K::Integer, "40", "",
       "sweep, steady_test = correlated: blocks after the transient, at least", 3, 100000},
      {"steady_blocks", K::Integer, "10", "",
       "sweep: last blocks the KE and phi trends are fitted over", 2, 1000},
      {"steady_max_blocks", K::Integer, "0", "",
       "sweep: the widest fit, where the blocks scatter too much to bound the drift over "
       "steady_blocks: twice as many, four times, ... up to this (0, or at most steady_blocks: "
       "no widening)",
       0, 100000},
      {"steady_ke_drift", K::Real, "0.05", "",
       "sweep: allowed KE drift over average_time by the fitted trend, relative to KE", 0, kInf,
       true},
      {"steady_phi_drift", K::Real, "0.003", "",
       "sweep: allowed phi drift over average_time by the fitted trend", 0, 1, true},
      {"steady_sigmas", K::Real, "2", "",
       "sweep: a trend counts at |slope| + steady_sigmas standard errors of the slope", 0, kInf},
      {"steady_max_wait", K::Real, "2000", "tau", "sweep: an angle not steady by then is unsteady",
       0, kInf, true},
      {"average_time", K::Real, "200", "tau", "sweep: averaging window of a steady flow", 0, kInf,
       true},
      {"sample_every", K::Real, "0.2", "tau", "sweep: configurations in the window", 0, kInf, true},
      {"stop_ke", K::Real, "1e-3", "m g d", "sweep: KE per sphere below which flow has stopped", 0,
       kInf, true},
      {"rest_ke", K::Real, "1e-8", "m g d", "sweep: KE per sphere of a static pile", 0, kInf, true},
      {"stop_damping", K::Real, "2", "sqrt(g/d)", "sweep: global damping once flow stopped", 0,
       kInf},
      {"max_relax", K::Real, "1000", "tau", "sweep: relaxation limit of a stopped pile", 0, kInf,
       true},
      {"static_configs", K::Integer, "5", "", "sweep: configurations of a static pile", 1, 1e6},
      {"static_spacing", K::Real, "1", "tau", "sweep: time between static configurations", 0, kInf,
       true},
      {"stiff_point",
       K::Choice,
       "true",
       "",
       "sweep: the paper's stiff point (Fig. 4 *): from the steady state at the lowest of "
       "sweep_angles that flowed steadily (the paper's 20 deg), k_n -> stiff_kn, k_t -> "
       "stiff_kt, dt -> dt sqrt(kn/stiff_kn) so that contacts stay resolved, gamma unchanged; "
       "wait, average, analyse into angle_<theta>_stiff/",
       0,
       0,
       false,
       {"true", "false"}},
      {"stiff_kn", K::Real, "2e7", "m g/d", "sweep: normal stiffness of the stiff point", 0, kInf,
       true},
      {"stiff_kt", K::Real, "", "m g/d",
       "sweep: tangential stiffness of the stiff point (default 2/7 stiff_kn)", 0, kInf},
      {"analyze_every", K::Real, "2", "tau",
       "interval of analysis samples (contact + particle dump frames, CSVs; 0 = off)", 0, kInf},
      {"analyze_from", K::Real, "10", "tau",
       "time of the first analysis sample (leaves out the pile's fall)", 0, kInf},
  };
}

std::string formatNumber(double v) {
  return fmt::format("{}", v);
}

// Well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF) without
// control characters: what a TOML basic string holds, so that config.toml reads back.
bool isPlainText(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f)
        return false;
      ++i;
      continue;
    }
    int more = 0;
    std::uint32_t cp = 0;
    if (c >= 0xc2 && c <= 0xdf)
      more = 1, cp = c & 0x1fu;
    else if (c >= 0xe0 && c <= 0xef)
      more = 2, cp = c & 0x0fu;
    else if (c >= 0xf0 && c <= 0xf4)
      more = 3, cp = c & 0x07u;
    else
      return false;
    if (i + static_cast<std::size_t>(more) >= s.size())
      return false;
    for (int k = 1; k <= more; ++k) {
      const auto d = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((d & 0xc0u) != 0x80u)
        return false;
      cp = cp << 6 | (d & 0x3fu);
    }
    if ((more == 2 && (cp < 0x800 || (cp >= 0xd800 && cp <= 0xdfff))) ||
        (more == 3 && (cp < 0x10000 || cp > 0x10ffff)))
      return false;
    i += static_cast<std::size_t>(more) + 1;
  }
  return true;
}

// A TOML basic string of plain text (isPlainText): quotes and backslashes escaped.
std::string tomlString(const std::string& v) {
  std::string out = "\"";
  for (char c : v) {
    if (c == '"' || c == '\\')
      out += '\\';
    out += c;
  }
  return out + '"';
}

// Whether text, as from_chars read it, is also a TOML number: an optional minus, an integer
// part without leading zeros, then digits after any point and an exponent of digits.
bool isTomlNumber(const std::string& t) {
  std::size_t i = 0;
  auto digits = [&] {
    const std::size_t from = i;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9')
      ++i;
    return i - from;
  };
  if (i < t.size() && t[i] == '-')
    ++i;
  const std::size_t intStart = i;
  const std::size_t intDigits = digits();
  if (intDigits == 0 || (intDigits > 1 && t[intStart] == '0'))
    return false;
  if (i < t.size() && t[i] == '.') {
    ++i;
    if (digits() == 0)
      return false;
  }
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-'))
      ++i;
    if (digits() == 0)
      return false;
  }
  return i == t.size();
}

double parseReal(const std::string& s, bool& ok) {
  double v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  auto [p, ec] = std::from_chars(b, e, v);
  ok = ec == std::errc() && p == e && std::isfinite(v);
  return v;
}
// The position of the first non-ASCII byte outside a comment or a one-line string, or npos.
// TOML allows such characters nowhere else (keys and values other than strings are ASCII), and
// toml++ 3.3 reaches __builtin_unreachable() (undefined behaviour) when it tests some of them,
// e.g. U+00A1 to U+0499, for whitespace: after a value, or after a backslash in a multi-line
// string. So they are refused before the text is parsed. A quote opens a string only where TOML
// lets one begin (a key at a line's start or after '.', a value after '=', '[', ',' or '{'),
// and never inside a bare value: toml++ reads a number, date or word after '=' up to a value
// terminator (blank, line end, ',', ']', '}' or '#'), quotes and brackets included, and tests
// what it reads for whitespace. From the first inline table on ('{'), every non-ASCII byte is
// refused, in strings too: telling an inline table's keys from its values needs a parser of its
// own, and chute refuses a table as a setting anyway. A UTF-8 byte-order mark at the start is
// skipped, as toml++ skips it.
std::size_t nonAsciiOutsideStrings(std::string_view t) {
  enum class In { Toml, Comment, Basic, Literal, MultiBasic, MultiLiteral } in = In::Toml;
  char last = '\n';    // the last character of the TOML text proper, blanks aside
  bool value = false;  // after a key's '=', up to the end of its line or array
  int arrays = 0;      // arrays open in a value
  bool bare = false;   // inside a bare value (a number, date, boolean or a mistake)
  bool tables = false; // an inline table has begun
  auto opensString = [&] {
    return !bare && (last == '\n' || last == '=' || last == '[' || last == ',' || last == '{' ||
                     last == '.');
  };
  auto lineEnds = [&] {
    last = '\n';
    if (arrays == 0)
      value = false;
  };
  auto ascii = [&](std::size_t i) { return static_cast<unsigned char>(t[i]) < 0x80; };
  // A run of quotes at i: a multi-line string ends with 3 to 5 (one or two of them its own).
  auto quotes = [&](std::size_t i, char q) {
    std::size_t n = 0;
    while (i + n < t.size() && t[i + n] == q)
      ++n;
    return n;
  };
  for (std::size_t i = t.starts_with("\xEF\xBB\xBF") ? 3 : 0; i < t.size(); ++i) {
    const char c = t[i];
    if (tables && !ascii(i))
      return i;
    switch (in) {
    case In::Toml:
      if (!ascii(i))
        return i;
      if (bare) {
        if (c != ' ' && c != '\t' && c != '\r' && c != '\n' && c != ',' && c != ']' && c != '}' &&
            c != '#')
          break;
        bare = false;
      }
      if (c == '#') {
        in = In::Comment;
      } else if (c == '\n') {
        lineEnds();
      } else if ((c == '"' || c == '\'') && opensString()) {
        const bool multi = quotes(i, c) >= 3;
        in = c == '"' ? (multi ? In::MultiBasic : In::Basic)
                      : (multi ? In::MultiLiteral : In::Literal);
        if (multi)
          i += 2;
        last = c;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        if (c == '=')
          value = true;
        else if (c == '{')
          tables = true;
        else if (c == '[' && value)
          ++arrays;
        else if (c == ']' && arrays > 0)
          --arrays;
        else if (value && c != ',' && c != '{' && c != '}' && c != '[' && c != ']')
          bare = true;
        last = c;
      }
      break;
    case In::Comment:
      if (c == '\n') {
        in = In::Toml;
        lineEnds();
      }
      break;
    case In::Basic:
    case In::Literal:
      if (c == '\n') {
        in = In::Toml;
        lineEnds();
      } else if (c == (in == In::Basic ? '"' : '\'')) {
        in = In::Toml;
        last = c;
      } else if (in == In::Basic && c == '\\')
        ++i; // the escaped character, whatever it is: toml++ checks it
      break;
    case In::MultiBasic:
    case In::MultiLiteral: {
      if (!ascii(i))
        return i;
      const char q = in == In::MultiBasic ? '"' : '\'';
      if (in == In::MultiBasic && c == '\\') {
        if (i + 1 < t.size() && !ascii(i + 1))
          return i + 1;
        ++i;
      } else if (c == q && quotes(i, q) >= 3) {
        i += std::min<std::size_t>(quotes(i, q), 5) - 1;
        in = In::Toml;
        last = q;
      }
      break;
    }
    }
  }
  return std::string_view::npos;
}
} // namespace

std::string SettingSpec::range() const {
  switch (kind) {
  case Kind::Choice: {
    std::string r = "one of";
    for (const auto& c : choices)
      r += " " + c;
    return r;
  }
  case Kind::Path:
    return "a readable file";
  case Kind::Text:
    return "see meaning";
  default: {
    const char* open = loOpen ? "(" : "[";
    std::string hiText = std::isinf(hi) ? "inf)" : formatNumber(hi) + "]";
    return fmt::format("{}{}, {}", open, formatNumber(lo), hiText);
  }
  }
}

const std::vector<SettingSpec>& Settings::specs() {
  static const std::vector<SettingSpec> s = makeSpecs();
  return s;
}

const SettingSpec* Settings::find(const std::string& key) {
  for (const auto& s : specs())
    if (s.key == key)
      return &s;
  return nullptr;
}

Settings::Settings() {
  for (const auto& s : specs())
    values_[s.key] = s.defaultValue;
}

void Settings::set(const std::string& key, const std::string& value, const std::string& origin) {
  const std::string where = origin.empty() ? "" : origin + ": ";
  const SettingSpec* spec = find(key);
  if (!spec)
    throw std::invalid_argument(
        fmt::format("{}unknown setting '{}' (see chute --help for the list)", where, key));
  const std::string expected =
      fmt::format("{}setting '{}' = '{}': expected {}{}", where, key, value,
                  spec->kind == K::Integer ? "an integer in " : "", spec->range());
  switch (spec->kind) {
  case K::Real:
  case K::Integer: {
    bool ok = false;
    const double v = parseReal(value, ok);
    if (!ok || (spec->kind == K::Integer && v != std::floor(v)))
      throw std::invalid_argument(expected);
    if (v < spec->lo || (spec->loOpen && v == spec->lo) || v > spec->hi)
      throw std::invalid_argument(expected);
    break;
  }
  case K::Choice: {
    bool ok = false;
    for (const auto& c : spec->choices)
      ok = ok || c == value;
    if (!ok)
      throw std::invalid_argument(expected);
    break;
  }
  case K::Path:
  case K::Text:
    // Path: opened (and checked) by its user, so the error names the file; Text: parsed and
    // checked by RunConfig. Either must read back from config.toml.
    if (!isPlainText(value))
      throw std::invalid_argument(fmt::format(
          "{}setting '{}': expected UTF-8 text without control characters", where, key));
    break;
  }
  values_[key] = value;
  explicit_[key] = true;
}

void Settings::setAssignment(const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument(fmt::format("--set '{}': expected KEY=VALUE", kv));
  set(kv.substr(0, eq), kv.substr(eq + 1), "--set");
}

void Settings::loadToml(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::invalid_argument(fmt::format("config {}: cannot open", path));
  std::stringstream text;
  text << in.rdbuf();
  loadTomlText(text.str(), path);
}

void Settings::loadTomlText(const std::string& text, const std::string& path) {
  if (const std::size_t at = nonAsciiOutsideStrings(text); at != std::string_view::npos) {
    const auto before = text.begin() + static_cast<std::ptrdiff_t>(at);
    const auto line = 1 + std::count(text.begin(), before, '\n');
    const std::size_t lineStart = at == 0 ? std::string::npos : text.rfind('\n', at - 1);
    const std::size_t column = lineStart == std::string::npos ? at + 1 : at - lineStart;
    throw std::invalid_argument(
        fmt::format("config {}:{}:{}: a non-ASCII character outside a one-line string or a comment",
                    path, line, column));
  }
  toml::table table;
  try {
    table = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw std::invalid_argument(
        fmt::format("config {}:{}:{}: {}", path, where.line, where.column, e.description()));
  }
  for (const auto& [k, node] : table) {
    const std::string key(k.str());
    std::string value;
    if (auto v = node.value<std::string>())
      value = *v;
    else if (auto i = node.value_exact<int64_t>())
      value = std::to_string(*i);
    else if (auto d = node.value_exact<double>())
      value = fmt::format("{}", *d);
    else if (auto b = node.value_exact<bool>())
      value = *b ? "true" : "false";
    else
      throw std::invalid_argument(fmt::format(
          "config {}: setting '{}' must be a number, a string or true/false", path, key));
    set(key, value, "config " + path);
  }
}

double Settings::real(const std::string& key) const {
  bool ok = false;
  const double v = parseReal(values_.at(key), ok);
  if (!ok)
    throw std::logic_error("setting " + key + " has no numeric value");
  return v;
}

long long Settings::integer(const std::string& key) const {
  return static_cast<long long>(real(key));
}

std::string Settings::text(const std::string& key) const {
  return values_.at(key);
}

std::string Settings::toToml() const {
  std::ostringstream out;
  out << "# Effective configuration of this run; `chute run config.toml` repeats it.\n";
  for (const auto& s : specs()) {
    const std::string& v = values_.at(s.key);
    if (v.empty()) {
      out << "# " << s.key << " = (unset)  # " << s.help << "\n";
      continue;
    }
    if (s.kind == K::Choice || s.kind == K::Path || s.kind == K::Text)
      out << s.key << " = " << tomlString(v);
    else if (s.kind == K::Integer)
      out << s.key << " = " << (isTomlNumber(v) ? v : fmt::format("{}", integer(s.key)));
    else
      out << s.key << " = " << (isTomlNumber(v) ? v : formatNumber(real(s.key)));
    out << "  # " << s.unit << (s.unit.empty() ? "" : ", ") << s.help << "\n";
  }
  return out.str();
}

std::string Settings::helpTable() {
  // Columns as wide as their widest entry, so that long keys and defaults keep the table aligned.
  std::size_t wKey = 3, wUnit = 4, wDefault = 7, wRange = 5;
  auto shown = [](const auto& s) {
    return s.defaultValue.empty() ? std::string("-") : s.defaultValue;
  };
  for (const auto& s : specs()) {
    wKey = std::max(wKey, s.key.size());
    wUnit = std::max(wUnit, s.unit.size());
    wDefault = std::max(wDefault, shown(s).size());
    wRange = std::max(wRange, s.range().size());
  }
  std::ostringstream out;
  auto row = [&](const std::string& key, const std::string& unit, const std::string& def,
                 const std::string& range, const std::string& help) {
    out << fmt::format("  {:<{}} {:<{}} {:<{}} {:<{}} {}\n", key, wKey, unit, wUnit, def, wDefault,
                       range, wRange, help);
  };
  row("KEY", "UNIT", "DEFAULT", "RANGE", "MEANING");
  for (const auto& s : specs())
    row(s.key, s.unit, shown(s), s.range(), s.help);
  return out.str();
}

} // namespace chute
