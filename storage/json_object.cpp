#include "hsc/storage/json_object.hpp"

#include <nlohmann/json.hpp>

namespace hsc::storage {

bool IsJsonObject(std::string_view text) {
  const auto value = nlohmann::json::parse(text, nullptr, false);
  return !value.is_discarded() && value.is_object();
}

}  // namespace hsc::storage
