// session.json as Session::open reads it, then what readers take from it (history, colour, check).
#include "core/session/session.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(session_json)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("session_json", [&] {
    const auto file = mdfuzz::writeScratch("session/session.json", {reinterpret_cast<const char*>(data), size});
    mdfuzz::writeScratch("session/journal.jsonl", "");
    const md::Session s = md::Session::open(file.parent_path(), md::Session::Mode::ReadOnly);
    (void)s.history();
    (void)s.colourSpace();
    (void)s.check();
  });
}
