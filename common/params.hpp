#pragma once
/// A module's declared parameters (libpointmatcher's way): each matcher, the mapper and each
/// spinning lidar declares its own, with name, doc, unit, default and bounds, next to its code. The scenario schema, `mineloop schema`
/// and the README tables are built from these declarations; values travel as ParamValues.
#include <map>
#include <string>
#include <vector>

namespace mineloop {

struct ParamDecl {
  enum class Type { kFloat, kInt, kBool };
  std::string name;  ///< e.g. "rings"; the scenario key is the module's prefix, then NAME
  Type type = Type::kFloat;
  std::string unit;  ///< e.g. "m"; empty for none
  double default_value = 0.0;
  double lo = 0.0, hi = 0.0;  ///< inclusive bounds (ignored for kBool)
  std::string doc;
};

/// Values by name, every declared parameter present (defaults filled in).
class ParamValues {
 public:
  ParamValues() = default;
  /// Every declaration's default.
  explicit ParamValues(const std::vector<ParamDecl>& decls);
  /// Sets a declared value; std::invalid_argument naming the parameter when it is unknown,
  /// not an integer where one is declared, or out of its bounds.
  void set(const std::string& name, double value);
  double get(const std::string& name) const;  ///< std::out_of_range when undeclared
  int getInt(const std::string& name) const { return static_cast<int>(get(name)); }
  bool getBool(const std::string& name) const { return get(name) != 0.0; }
  const std::vector<ParamDecl>& decls() const { return decls_; }

 private:
  std::vector<ParamDecl> decls_;
  std::map<std::string, double> values_;
};

}  // namespace mineloop
