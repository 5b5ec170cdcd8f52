// The sequence count's type (it outgrows 64 bits at long horizons) and its decimal text.
#pragma once
#include <string>

namespace apx::engine {

using Count = unsigned __int128;
std::string count_str(Count c);  // work.cpp

}  // namespace apx::engine
