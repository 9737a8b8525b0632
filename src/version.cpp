#include "supercav/version.hpp"

namespace supercav {

std::string_view version() { return SUPERCAV_VERSION; }

}  // namespace supercav
