// Strict reading of YAML files (configs, manifests, recording.yaml, the hand model): typed
// values, every problem collected with its file, line and key path, unknown keys reported, one
// InputError at the end.
//
// Use:
//
//   YamlDoc doc = YamlDoc::load(path);            // parse errors: InputError "FILE:LINE: ..."
//   YamlMap root = doc.root();                    // the document must be a mapping
//   auto fmt   = root.get<std::string>("format");              // required
//   auto rate  = root.get_optional<double>("rate_hz");         // optional
//   auto q     = root.get<Quatd>("q_seg_imu");                 // [w, x, y, z], unit within 1e-3
//   YamlMap seg = root.map("segment");                         // required nested mapping
//   if (rate && *rate <= 0) root.problem("rate_hz", "must be > 0");   // a rule of your own
//   for (YamlMap item : root.list_of_maps("phases", false)) ...      // [{...}, {...}]
//   doc.finish();  // adds "unknown key" for every key no one asked for, then throws one
//                  // InputError listing every problem (one per line), or returns.
//
// Messages read "FILE:LINE: key.path = VALUE: rule", e.g.
//   "model.yaml:14: fingers.index.segments.medial.q_seg_imu = [1, 0, 0, 0.2] (norm 1.02): must be
//    a unit quaternion (norm within 1e-3 of 1)".
// Getters never throw: on a problem they record it and return a default value (0, "", identity,
// or an empty handle whose getters stay silent), so that reading goes on and every problem is
// found in one pass. Check doc.ok() before using values that feed further computation, or just
// call finish() and use the values only after it returns.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "handkin/model/rotation.h"

namespace handkin::io {

class YamlDoc;

/// A handle on one mapping of a YamlDoc (cheap to copy; valid while the YamlDoc lives).
class YamlMap {
 public:
  /// Key path of this map ("" for the root, "fingers.index" ...), and of a key in it.
  const std::string& path() const;
  std::string path(const std::string& key) const;
  /// False when the map itself was missing or not a mapping (already reported).
  bool valid() const;
  bool has(const std::string& key) const;
  /// All keys, in file order; they count as known (the caller validates the names).
  std::vector<std::string> keys() const;

  /// Required value: missing or wrong type is a problem; returns T{} (identity quaternion) then.
  /// T: double (finite), int, std::int64_t, bool (true/false), std::string (a scalar),
  /// Vec3d ([x, y, z]), Quatd ([w, x, y, z], unit within 1e-3, returned normalized),
  /// Mat3d ([[row0], [row1], [row2]]), std::vector<double>, std::vector<std::string>.
  template <typename T>
  T get(const std::string& key) const;
  /// Optional value: absent -> nullopt; present but wrong -> a problem and nullopt.
  template <typename T>
  std::optional<T> get_optional(const std::string& key) const;

  /// Nested mapping: required (missing -> problem, invalid handle) or optional.
  /// `expected` is added to the message when it is missing, e.g. " {x, y} (a finger needs ...)".
  YamlMap map(const std::string& key, const std::string& expected = "") const;
  std::optional<YamlMap> optional_map(const std::string& key) const;
  /// A sequence of mappings ([] when absent and not required).
  std::vector<YamlMap> list_of_maps(const std::string& key, bool required) const;

  /// Records "FILE:LINE: path.key = VALUE: message" (the value as found in the file).
  void problem(const std::string& key, const std::string& message) const;
  /// Records "FILE:LINE: path.key: message" at the key's line (e.g. an unknown name among keys()).
  void key_problem(const std::string& key, const std::string& message) const;
  /// Records "FILE:LINE: path: message" for the map itself.
  void problem_here(const std::string& message) const;
  /// The raw node (null node when absent), for callers that need more than the getters.
  YAML::Node node(const std::string& key) const;

 private:
  friend class YamlDoc;
  YamlMap(YamlDoc* doc, std::size_t index) : doc_(doc), index_(index) {}
  YamlDoc* doc_;
  std::size_t index_;
};

class YamlDoc {
 public:
  /// Parses YAML text; `name` is used in messages. Invalid YAML is an InputError
  /// "NAME:LINE: invalid YAML: ...".
  static YamlDoc parse(const std::string& text, const std::string& name);
  /// Reads a file (missing/unreadable: InputError naming it) and parses it.
  static YamlDoc load(const std::filesystem::path& file);

  YamlDoc(YamlDoc&&) noexcept;
  YamlDoc& operator=(YamlDoc&&) noexcept;
  ~YamlDoc();

  const std::string& name() const;
  /// The document's root mapping; an empty document or a non-mapping root is a problem.
  YamlMap root();
  /// A problem at a node (line taken from the node; key path given by the caller).
  void add_problem(const YAML::Node& at, const std::string& key_path, const std::string& message);
  bool ok() const;
  /// All problems so far, each "NAME:LINE: ..." (unknown keys are added by finish()).
  std::vector<std::string> problems() const;
  /// Adds the unknown-key problems, then throws one InputError listing every problem (the first
  /// line names the file and the count, then one problem per line, ordered by line), or returns.
  void finish();

 private:
  friend class YamlMap;
  YamlDoc() = default;
  struct State;
  std::unique_ptr<State> s_;
};

/// A short flow rendering of a node for messages ("[1, 0, 0, 0.2]", "{a: 1}", "null").
std::string render_yaml(const YAML::Node& node, std::size_t max_chars = 80);

/// Runs `parse` (a reader built on YamlDoc) and turns any stray yaml-cpp exception into an
/// InputError naming `name`, so that no YAML input can escape as another exception type.
template <typename F>
auto guard_yaml(const std::string& name, F&& parse) -> decltype(parse());

/// Parses a YAML text, turning yaml-cpp's exceptions into InputError "NAME:LINE: invalid YAML".
YAML::Node parse_yaml_text(const std::string& text, const std::string& name);

/// Reads a whole (small) text file; InputError when it cannot be read.
/// The largest YAML file read (models, recording.yaml, chip calibrations, estimator
/// configurations, manifests): 4 MiB, a hundred times a full model with every optional block.
inline constexpr std::size_t kMaxYamlFileBytes = std::size_t{4} << 20;
std::string read_text_file(const std::filesystem::path& file);

/// Quotes a string for YAML output when needed (plain when it is a simple word that does not read
/// as a number, bool or null; else double-quoted with escapes).
std::string yaml_quote(const std::string& s);
/// Shortest round-trip text of a double for YAML (".nan", ".inf", "-.inf" for non-finite).
std::string yaml_number(double v);
/// "[a, b, c]" of yaml_number.
std::string yaml_vec(const Vec3d& v);
/// "[w, x, y, z]" with w >= 0.
std::string yaml_quat(const Quatd& q);

[[noreturn]] void throw_yaml_exception(const std::string& name, const YAML::Exception& e);

template <typename F>
auto guard_yaml(const std::string& name, F&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const YAML::Exception& e) {
    throw_yaml_exception(name, e);
  }
}

}  // namespace handkin::io
