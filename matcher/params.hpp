#pragma once
/// The matchers' declared parameters: common/params.hpp (scenario keys matcher.NAME for the
/// paper's, matcher.KIND.NAME for every other matcher's).
#include "common/params.hpp"

namespace mineloop::matcher {

using mineloop::ParamDecl;
using mineloop::ParamValues;

}  // namespace mineloop::matcher
