#pragma once
/// Reading JSON fields with errors that name where the value was read from.
#include <nlohmann/json.hpp>
#include <string>

#include "common/error.hpp"

namespace mineloop {

/// `text` parsed as JSON, or InputError "`where`: not valid JSON (...)".
inline nlohmann::json parseJson(const std::string& text, const std::string& where) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": not valid JSON (" + e.what() + ")");
  }
}

/// j[key], or InputError "`where`: missing "key"".
inline const nlohmann::json& jsonField(const nlohmann::json& j, const char* key,
                                       const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(where + ": missing \"" + key + "\"");
  return j.at(key);
}

/// j[key] as a number, or InputError naming `where` and the key.
inline double jsonNumber(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json& v = jsonField(j, key, where);
  if (!v.is_number()) throw InputError(where + ": \"" + key + "\" is not a number");
  return v.get<double>();
}

/// j[key] as a string, or InputError naming `where` and the key.
inline std::string jsonString(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json& v = jsonField(j, key, where);
  if (!v.is_string()) throw InputError(where + ": \"" + key + "\" is not a string");
  return v.get<std::string>();
}

}  // namespace mineloop
