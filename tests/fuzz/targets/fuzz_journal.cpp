// journal.jsonl: the entries and what resume takes from them.
#include "core/session/journal.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(journal)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("journal", [&] {
    const auto file = mdfuzz::writeScratch("journal.jsonl", {reinterpret_cast<const char*>(data), size});
    const md::Journal j(file);
    bool torn = false;
    (void)j.entries(&torn);
    (void)j.framesDone();
    (void)j.hdrDone();
  });
}
