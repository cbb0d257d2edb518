// The Zaber ASCII reply parser, line by line, and the warning texts of what it parses.
#include "devices/stage/zaber_protocol.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(zaber_reply)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("zaber_reply", [&] {
    namespace zaber = md::dev::zaber;
    const std::string_view in(reinterpret_cast<const char*>(data), size);
    size_t from = 0;
    while (from <= in.size()) {
      const size_t nl = in.find('\n', from);
      const std::string_view line = in.substr(from, nl == std::string_view::npos ? std::string_view::npos : nl - from + 1);
      if (auto r = zaber::parseReply(line)) {
        (void)zaber::isFault(r->warning);
        (void)zaber::warningText(r->warning);
        (void)zaber::formatReply(*r);
      }
      if (nl == std::string_view::npos) break;
      from = nl + 1;
    }
  });
}
