#include "handkin/io/yaml_util.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "handkin/io/errors.h"
#include "text_input.h"

namespace handkin::io {

namespace {

struct MapState {
  YAML::Node node;
  std::string path;
  bool valid = false;
  std::vector<std::string> asked;  // keys asked for, in order (the "expected" list)
  bool all_known = false;          // keys() was called
};

struct Problem {
  std::int64_t line = 0;
  std::string key;
  std::string text;  // without the "NAME:LINE: " prefix
};

std::int64_t line_of(const YAML::Node& n) {
  if (!n.IsDefined()) return 0;
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? static_cast<std::int64_t>(m.line) + 1 : 0;
}

// "key = value: rule", but "key = value (norm 2): rule" when the message starts with a remark.
const char* sep(const std::string& message) {
  return !message.empty() && message[0] == '(' ? " " : ": ";
}

bool is_quoted(const YAML::Node& n) { return n.IsScalar() && n.Tag() == "!"; }

bool parse_number(const YAML::Node& n, double& v, std::string& msg) {
  if (!n.IsScalar() || is_quoted(n)) {
    msg = is_quoted(n) ? "expected a number, found a quoted string" : "expected a number";
    return false;
  }
  const std::string& s = n.Scalar();
  std::string_view sv = s;
  if (!sv.empty() && sv.front() == '+') sv.remove_prefix(1);
  const auto r = std::from_chars(sv.data(), sv.data() + sv.size(), v);
  if (sv.empty() || r.ec != std::errc() || r.ptr != sv.data() + sv.size()) {
    std::string low = s;
    for (char& c : low) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    msg = (low == ".nan" || low == ".inf" || low == "-.inf" || low == "+.inf")
              ? "expected a finite number"
              : "expected a number";
    return false;
  }
  if (!std::isfinite(v)) {
    msg = "expected a finite number";
    return false;
  }
  return true;
}

template <typename T>
T default_value() {
  if constexpr (std::is_same_v<T, Quatd>) {
    return Quatd::Identity();
  } else if constexpr (std::is_same_v<T, Vec3d>) {
    return Vec3d::Zero();
  } else if constexpr (std::is_same_v<T, Mat3d>) {
    return Mat3d::Identity();
  } else {
    return T{};
  }
}

template <typename T>
const char* type_desc() {
  if constexpr (std::is_same_v<T, double>) return "a number";
  if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::int64_t>) return "an integer";
  if constexpr (std::is_same_v<T, bool>) return "true or false";
  if constexpr (std::is_same_v<T, std::string>) return "a string";
  if constexpr (std::is_same_v<T, Vec3d>) return "a list of 3 numbers [x, y, z]";
  if constexpr (std::is_same_v<T, Quatd>) return "a unit quaternion [w, x, y, z]";
  if constexpr (std::is_same_v<T, Mat3d>) return "a 3x3 matrix [[a, b, c], [d, e, f], [g, h, i]]";
  if constexpr (std::is_same_v<T, std::vector<double>>) return "a list of numbers";
  if constexpr (std::is_same_v<T, std::vector<std::string>>) return "a list of strings";
  return "a value";
}

bool parse_vec(const YAML::Node& n, std::size_t size, double* out, std::string& msg) {
  if (!n.IsSequence() || n.size() != size) {
    msg = "expected a list of " + std::to_string(size) + " numbers";
    return false;
  }
  for (std::size_t i = 0; i < size; ++i) {
    std::string m;
    if (!parse_number(n[i], out[i], m)) {
      msg = "element " + std::to_string(i + 1) + " '" + render_yaml(n[i]) + "': " + m;
      return false;
    }
  }
  return true;
}

template <typename T>
bool convert(const YAML::Node& n, T& out, std::string& msg) {
  if constexpr (std::is_same_v<T, double>) {
    return parse_number(n, out, msg);
  } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::int64_t>) {
    std::int64_t v = 0;
    const std::string& s = n.IsScalar() ? n.Scalar() : std::string();
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (!n.IsScalar() || is_quoted(n) || s.empty() || r.ec != std::errc() ||
        r.ptr != s.data() + s.size() ||
        v < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
        v > static_cast<std::int64_t>(std::numeric_limits<T>::max())) {
      msg = "expected an integer";
      return false;
    }
    out = static_cast<T>(v);
    return true;
  } else if constexpr (std::is_same_v<T, bool>) {
    if (n.IsScalar() && !is_quoted(n)) {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return out = true, true;
      if (s == "false" || s == "False" || s == "FALSE") return out = false, true;
    }
    msg = "expected true or false";
    return false;
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!n.IsScalar()) {
      msg = "expected a string";
      return false;
    }
    out = n.Scalar();
    return true;
  } else if constexpr (std::is_same_v<T, Vec3d>) {
    return parse_vec(n, 3, out.data(), msg);
  } else if constexpr (std::is_same_v<T, Quatd>) {
    double v[4];
    if (!parse_vec(n, 4, v, msg)) {
      msg += " [w, x, y, z] (a unit quaternion)";
      return false;
    }
    const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
    if (!(std::abs(norm - 1.0) <= 1e-3)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "(norm %.6g): ", norm);
      msg = std::string(buf) + "must be a unit quaternion (norm within 1e-3 of 1)";
      return false;
    }
    out = Quatd(v[0] / norm, v[1] / norm, v[2] / norm, v[3] / norm);
    return true;
  } else if constexpr (std::is_same_v<T, Mat3d>) {
    if (!n.IsSequence() || n.size() != 3) {
      msg = "expected a 3x3 matrix as 3 rows [[a, b, c], [d, e, f], [g, h, i]]";
      return false;
    }
    for (int r = 0; r < 3; ++r) {
      double row[3];
      std::string m;
      if (!parse_vec(n[r], 3, row, m)) {
        msg = "row " + std::to_string(r + 1) + ": " + m;
        return false;
      }
      for (int c = 0; c < 3; ++c) out(r, c) = row[c];
    }
    return true;
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    if (!n.IsSequence()) {
      msg = "expected a list of numbers";
      return false;
    }
    out.resize(n.size());
    return n.size() == 0 || parse_vec(n, n.size(), out.data(), msg);
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    if (!n.IsSequence()) {
      msg = "expected a list of strings";
      return false;
    }
    out.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      if (!n[i].IsScalar()) {
        msg = "element " + std::to_string(i + 1) + ": expected a string";
        return false;
      }
      out.push_back(n[i].Scalar());
    }
    return true;
  } else {
    static_assert(sizeof(T) == 0, "unsupported type for YamlMap::get");
  }
}

}  // namespace

struct YamlDoc::State {
  std::string name;
  YAML::Node root;
  std::deque<MapState> maps;
  std::vector<Problem> problems;
  std::optional<std::size_t> root_index;
  bool finished = false;

  std::size_t open_map(const YAML::Node& node, std::string path, bool report_missing,
                       const YAML::Node& parent, const std::string& what) {
    MapState ms;
    ms.path = std::move(path);
    if (node.IsDefined() && node.IsMap()) {
      ms.node = node;
      ms.valid = true;
      std::vector<std::string> seen;
      for (auto it = node.begin(); it != node.end(); ++it) {
        const std::string key_path = ms.path.empty() ? std::string() : ms.path + ".";
        if (!it->first.IsScalar()) {
          add(line_of(it->first), ms.path,
              (ms.path.empty() ? std::string("") : ms.path + ": ") + "key " +
                  render_yaml(it->first) + ": expected a plain name");
          continue;
        }
        const std::string& k = it->first.Scalar();
        if (std::find(seen.begin(), seen.end(), k) != seen.end())
          add(line_of(it->first), key_path + k, key_path + k + ": duplicate key");
        seen.push_back(k);
      }
    } else if (node.IsDefined() && !node.IsNull()) {
      add(line_of(node), ms.path,
          ms.path + " = " + render_yaml(node) + ": expected a mapping" + what);
    } else if (report_missing) {
      if (node.IsDefined()) {
        add(line_of(node), ms.path, ms.path + " is empty: expected a mapping" + what);
      } else {
        add(line_of(parent), ms.path, ms.path + ": missing, expected a mapping" + what);
      }
    }
    maps.push_back(std::move(ms));
    return maps.size() - 1;
  }

  void add(std::int64_t line, std::string key, std::string text) {
    problems.push_back({line, std::move(key), std::move(text)});
  }
};

// ---------------------------------------------------------------------------------------------

const std::string& YamlMap::path() const { return doc_->s_->maps[index_].path; }

std::string YamlMap::path(const std::string& key) const {
  const std::string& p = path();
  return p.empty() ? key : p + "." + key;
}

bool YamlMap::valid() const { return doc_->s_->maps[index_].valid; }

bool YamlMap::has(const std::string& key) const {
  const MapState& ms = doc_->s_->maps[index_];
  if (!ms.valid) return false;
  const YAML::Node& n = ms.node;
  return static_cast<bool>(n[key]);
}

std::vector<std::string> YamlMap::keys() const {
  MapState& ms = doc_->s_->maps[index_];
  std::vector<std::string> out;
  if (!ms.valid) return out;
  ms.all_known = true;
  for (auto it = ms.node.begin(); it != ms.node.end(); ++it)
    if (it->first.IsScalar()) out.push_back(it->first.Scalar());
  return out;
}

YAML::Node YamlMap::node(const std::string& key) const {
  MapState& ms = doc_->s_->maps[index_];
  if (std::find(ms.asked.begin(), ms.asked.end(), key) == ms.asked.end()) ms.asked.push_back(key);
  if (!ms.valid) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& n = ms.node;
  YAML::Node value = n[key];
  // A missing key gives a "zombie" node whose every accessor throws; hand out a plain undefined
  // node instead so that callers can test IsScalar() and friends safely.
  if (!value.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
  return value;
}

void YamlMap::key_problem(const std::string& key, const std::string& message) const {
  const MapState& ms = doc_->s_->maps[index_];
  std::int64_t line = line_of(ms.node);
  if (ms.valid)
    for (auto it = ms.node.begin(); it != ms.node.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == key) {
        line = line_of(it->first);
        break;
      }
  doc_->s_->add(line, path(key), path(key) + ": " + message);
}

template <typename T>
T YamlMap::get(const std::string& key) const {
  const YAML::Node n = node(key);
  if (!valid()) return default_value<T>();
  if (!n.IsDefined()) {
    doc_->s_->add(line_of(doc_->s_->maps[index_].node), path(key),
                  path(key) + ": missing, expected " + type_desc<T>());
    return default_value<T>();
  }
  T out = default_value<T>();
  std::string msg;
  if (!convert<T>(n, out, msg)) {
    doc_->add_problem(n, path(key), path(key) + " = " + render_yaml(n) + sep(msg) + msg);
    return default_value<T>();
  }
  return out;
}

template <typename T>
std::optional<T> YamlMap::get_optional(const std::string& key) const {
  const YAML::Node n = node(key);
  if (!valid() || !n.IsDefined()) return std::nullopt;
  T out = default_value<T>();
  std::string msg;
  if (!convert<T>(n, out, msg)) {
    doc_->add_problem(n, path(key), path(key) + " = " + render_yaml(n) + sep(msg) + msg);
    return std::nullopt;
  }
  return out;
}

#define HANDKIN_YAML_GET(T)                             \
  template T YamlMap::get<T>(const std::string&) const; \
  template std::optional<T> YamlMap::get_optional<T>(const std::string&) const;
HANDKIN_YAML_GET(double)
HANDKIN_YAML_GET(int)
HANDKIN_YAML_GET(std::int64_t)
HANDKIN_YAML_GET(bool)
HANDKIN_YAML_GET(std::string)
HANDKIN_YAML_GET(Vec3d)
HANDKIN_YAML_GET(Quatd)
HANDKIN_YAML_GET(Mat3d)
HANDKIN_YAML_GET(std::vector<double>)
HANDKIN_YAML_GET(std::vector<std::string>)
#undef HANDKIN_YAML_GET

YamlMap YamlMap::map(const std::string& key, const std::string& expected) const {
  const YAML::Node n = node(key);
  const bool report = valid();
  return YamlMap(doc_,
                 doc_->s_->open_map(n, path(key), report, doc_->s_->maps[index_].node, expected));
}

std::optional<YamlMap> YamlMap::optional_map(const std::string& key) const {
  const YAML::Node n = node(key);
  if (!valid() || !n.IsDefined()) return std::nullopt;
  return YamlMap(doc_, doc_->s_->open_map(n, path(key), true, doc_->s_->maps[index_].node, ""));
}

std::vector<YamlMap> YamlMap::list_of_maps(const std::string& key, bool required) const {
  const YAML::Node n = node(key);
  std::vector<YamlMap> out;
  if (!valid()) return out;
  if (!n.IsDefined()) {
    if (required)
      doc_->s_->add(line_of(doc_->s_->maps[index_].node), path(key),
                    path(key) + ": missing, expected a list of mappings");
    return out;
  }
  if (!n.IsSequence()) {
    doc_->add_problem(n, path(key),
                      path(key) + " = " + render_yaml(n) + ": expected a list of mappings");
    return out;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = path(key) + "[" + std::to_string(i) + "]";
    out.push_back(YamlMap(doc_, doc_->s_->open_map(n[i], p, true, n, "")));
  }
  return out;
}

void YamlMap::problem(const std::string& key, const std::string& message) const {
  const YAML::Node n = node(key);
  if (n.IsDefined())
    doc_->add_problem(n, path(key), path(key) + " = " + render_yaml(n) + sep(message) + message);
  else
    doc_->s_->add(line_of(doc_->s_->maps[index_].node), path(key), path(key) + ": " + message);
}

void YamlMap::problem_here(const std::string& message) const {
  const MapState& ms = doc_->s_->maps[index_];
  doc_->s_->add(line_of(ms.node), ms.path, (ms.path.empty() ? "" : ms.path + ": ") + message);
}

// ---------------------------------------------------------------------------------------------

YamlDoc YamlDoc::parse(const std::string& text, const std::string& name) {
  YamlDoc doc;
  doc.s_ = std::make_unique<State>();
  doc.s_->name = name;
  doc.s_->root = parse_yaml_text(text, name);
  return doc;
}

YamlDoc YamlDoc::load(const std::filesystem::path& file) {
  return parse(read_text_file(file), file.string());
}

YamlDoc::YamlDoc(YamlDoc&&) noexcept = default;
YamlDoc& YamlDoc::operator=(YamlDoc&&) noexcept = default;
YamlDoc::~YamlDoc() = default;

const std::string& YamlDoc::name() const { return s_->name; }

YamlMap YamlDoc::root() {
  if (s_->root_index) return YamlMap(this, *s_->root_index);
  const YAML::Node& r = s_->root;
  if (!r.IsDefined() || r.IsNull()) {
    s_->add(0, "", "empty document, expected a mapping of keys");
    s_->maps.push_back(MapState{});
  } else if (!r.IsMap()) {
    s_->add(line_of(r), "", "the document is " + render_yaml(r) + ", expected a mapping of keys");
    s_->maps.push_back(MapState{});
  } else {
    s_->open_map(r, "", true, r, "");
  }
  s_->root_index = s_->maps.size() - 1;
  return YamlMap(this, *s_->root_index);
}

void YamlDoc::add_problem(const YAML::Node& at, const std::string& key_path,
                          const std::string& message) {
  s_->add(line_of(at), key_path, message);
}

bool YamlDoc::ok() const { return s_->problems.empty(); }

std::vector<std::string> YamlDoc::problems() const {
  std::vector<std::string> out;
  for (const Problem& p : s_->problems)
    out.push_back(s_->name + (p.line > 0 ? ":" + std::to_string(p.line) : std::string()) + ": " +
                  p.text);
  return out;
}

void YamlDoc::finish() {
  if (!s_->finished) {
    s_->finished = true;
    for (const MapState& ms : s_->maps) {
      if (!ms.valid || ms.all_known) continue;
      for (auto it = ms.node.begin(); it != ms.node.end(); ++it) {
        if (!it->first.IsScalar()) continue;
        const std::string& k = it->first.Scalar();
        if (std::find(ms.asked.begin(), ms.asked.end(), k) != ms.asked.end()) continue;
        const std::string p = ms.path.empty() ? k : ms.path + "." + k;
        std::string expected;
        for (std::size_t i = 0; i < ms.asked.size(); ++i) expected += (i ? ", " : "") + ms.asked[i];
        s_->add(line_of(it->first), p,
                p + ": unknown key" +
                    (expected.empty() ? std::string(", expected no keys here")
                                      : ", expected one of: " + expected));
      }
    }
  }
  if (s_->problems.empty()) return;
  std::stable_sort(s_->problems.begin(), s_->problems.end(),
                   [](const Problem& a, const Problem& b) { return a.line < b.line; });
  const std::vector<std::string> lines = problems();
  std::string msg;
  if (lines.size() == 1) {
    msg = lines[0];
  } else {
    msg = s_->name + ": " + std::to_string(lines.size()) + " problems:";
    for (const std::string& l : lines) msg += "\n  " + l;
  }
  const Problem& first = s_->problems.front();
  throw InputError(s_->name, first.line, first.key, msg);
}

// ---------------------------------------------------------------------------------------------

namespace {
void render_into(const YAML::Node& n, std::string& out, std::size_t max_chars, int depth) {
  if (out.size() > max_chars) return;
  if (depth > 8) {  // also stops cycles made with anchors and aliases
    out += "...";
    return;
  }
  if (!n.IsDefined()) {
    out += "(absent)";
  } else if (n.IsNull()) {
    out += "null";
  } else if (n.IsScalar()) {
    out += is_quoted(n) ? "'" + n.Scalar() + "'" : n.Scalar();
  } else if (n.IsSequence()) {
    out += '[';
    for (std::size_t i = 0; i < n.size() && out.size() <= max_chars; ++i) {
      if (i) out += ", ";
      render_into(n[i], out, max_chars, depth + 1);
    }
    out += ']';
  } else if (n.IsMap()) {
    out += '{';
    bool first = true;
    for (auto it = n.begin(); it != n.end() && out.size() <= max_chars; ++it) {
      if (!first) out += ", ";
      render_into(it->first, out, max_chars, depth + 1);
      out += ": ";
      render_into(it->second, out, max_chars, depth + 1);
      first = false;
    }
    out += '}';
  }
}
}  // namespace

std::string render_yaml(const YAML::Node& n, std::size_t max_chars) {
  std::string out;
  render_into(n, out, max_chars, 0);
  if (out.size() > max_chars) out = out.substr(0, max_chars) + "...";
  // Keep messages on one line.
  for (char& c : out)
    if (c == '\n' || c == '\r') c = ' ';
  return detail::printable(out, max_chars + 3);
}

void throw_yaml_exception(const std::string& name, const YAML::Exception& e) {
  const std::int64_t line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
  throw_input_error(name, line, "unexpected YAML structure: " + e.msg);
}

YAML::Node parse_yaml_text(const std::string& text, const std::string& name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const std::int64_t line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    throw_input_error(name, line, "invalid YAML: " + e.msg);
  }
}

std::string read_text_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw_input_error(file.string(), 0, "is a folder, expected a file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw_input_error(file.string(), 0, std::string("cannot open: ") + std::strerror(errno));
  // Read in pieces, up to the cap: a YAML document holds ~250 bytes of nodes per byte of list
  // text, and a device (/dev/zero) or a runaway file would otherwise take all memory.
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxYamlFileBytes)
      throw_input_error(file.string(), 0,
                        "larger than " + std::to_string(kMaxYamlFileBytes >> 20) +
                            " MiB: expected a YAML file of at most that size");
  }
  if (in.bad()) throw_input_error(file.string(), 0, "read error");
  return text;
}

std::string yaml_quote(const std::string& s) {
  bool plain = !s.empty() && (std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_');
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '/' ||
          c == '-'))
      plain = false;
  if (plain) {
    std::string low = s;
    for (char& c : low) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    for (const char* w : {"true", "false", "yes", "no", "on", "off", "null", "y", "n"})
      if (low == w) plain = false;
  }
  if (plain) return s;
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char hex[8];
          std::snprintf(hex, sizeof hex, "\\x%02x", c);
          out += hex;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string yaml_number(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  // "1e-04" -> "1.0e-04": YAML 1.1 readers (PyYAML) need the dot to see a float.
  const std::size_t e = s.find('e');
  if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
  return s;
}

std::string yaml_vec(const Vec3d& v) {
  return "[" + yaml_number(v.x()) + ", " + yaml_number(v.y()) + ", " + yaml_number(v.z()) + "]";
}

std::string yaml_quat(const Quatd& q_in) {
  Quatd q = q_in;
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return "[" + yaml_number(q.w()) + ", " + yaml_number(q.x()) + ", " + yaml_number(q.y()) + ", " +
         yaml_number(q.z()) + "]";
}

}  // namespace handkin::io
