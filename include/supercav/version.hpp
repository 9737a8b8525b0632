#pragma once
/// The version of this build of supercav.

#include <string_view>

namespace supercav {

/// The project version, "MAJOR.MINOR.PATCH" from CMakeLists.txt.
std::string_view version();

}  // namespace supercav
