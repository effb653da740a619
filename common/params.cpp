#include "common/params.hpp"

#include <cmath>
#include <stdexcept>

namespace mineloop {

ParamValues::ParamValues(const std::vector<ParamDecl>& decls) : decls_(decls) {
  for (const ParamDecl& d : decls_) values_[d.name] = d.default_value;
}

void ParamValues::set(const std::string& name, double value) {
  for (const ParamDecl& d : decls_) {
    if (d.name != name) continue;
    if (d.type == ParamDecl::Type::kBool && value != 0.0 && value != 1.0)
      throw std::invalid_argument(name + ": expected true or false");
    if (d.type == ParamDecl::Type::kInt && value != std::floor(value))
      throw std::invalid_argument(name + ": expected an integer");
    if (d.type != ParamDecl::Type::kBool && !(value >= d.lo && value <= d.hi))
      throw std::invalid_argument(name + " is out of its range");
    values_[name] = value;
    return;
  }
  throw std::invalid_argument("unknown parameter '" + name + "'");
}

double ParamValues::get(const std::string& name) const { return values_.at(name); }

}  // namespace mineloop
