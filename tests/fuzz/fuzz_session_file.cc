// libFuzzer target: the desktop application's session file reader (SessionFromJson, then the
// writer on what was accepted). Built where Qt 6 Core is found: the reader uses Qt's JSON.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/util/error.h"
#include "ui/model/session_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const boresight::ui::SessionFile session =
        boresight::ui::SessionFromJson(text, "session.bsession.json");
    (void)boresight::ui::SessionToJson(session);
  } catch (const boresight::Error&) {
  }
  return 0;
}
