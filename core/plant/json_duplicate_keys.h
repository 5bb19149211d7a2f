// JSON allows a key twice in one object and readers then disagree on which counts (Qt keeps
// the last). Used by the robot protocol's codec to refuse such requests; usable by any reader.
#pragma once

#include <string>

namespace eq {

/// The first key that appears twice in one object of the JSON text `json` (which must already
/// have parsed as JSON), as a path: "cmd", "controls[2].name"; empty if every key is unique.
/// Keys are compared as written (two spellings of one key through escapes are not caught).
std::string firstDuplicateJsonKey(const std::string& json);

}  // namespace eq
