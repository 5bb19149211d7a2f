// libFuzzer target for the project loader (issue 16.8): any bytes through parseProject() must
// be accepted or refused with a ProjectError naming the file; anything else (another exception,
// a crash, an ASan / UBSan report, a hang) is a finding. Built by clang in the sanitizer build
// (tests/fuzz/CMakeLists.txt) and run for a fixed time by scripts/test.sh.
#include <QByteArray>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/project/project.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const QByteArray text(reinterpret_cast<const char*>(data), static_cast<int>(size));
  try {
    eq::parseProject(text, "fuzz.json");
  } catch (const eq::ProjectError& e) {
    if (std::strncmp(e.what(), "fuzz.json: ", 11) != 0) {
      std::fprintf(stderr, "refusal without the file name: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
