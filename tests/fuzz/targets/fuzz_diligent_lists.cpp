// A DiLiGenT folder's three lists (import): the input is filenames.txt, light_directions.txt and
// light_intensities.txt separated by lines of "====".
#include "core/importer/importer.hpp"
#include "fuzz/fuzz_target.hpp"

MD_FUZZ_TARGET(diligent_lists)(const uint8_t* data, size_t size) {
  return mdfuzz::guarded("diligent_lists", [&] {
    const std::string_view in(reinterpret_cast<const char*>(data), size);
    const char* names[] = {"filenames.txt", "light_directions.txt", "light_intensities.txt"};
    size_t from = 0;
    for (int k = 0; k < 3; ++k) {
      size_t to = k < 2 ? in.find("\n====\n", from) : std::string_view::npos;
      const std::string_view part = from <= in.size() ? in.substr(from, to == std::string_view::npos ? std::string_view::npos : to - from)
                                                      : std::string_view();
      mdfuzz::writeScratch(std::string("diligent/") + names[k], part);
      from = to == std::string_view::npos ? in.size() + 1 : to + 6;
    }
    (void)md::importer::readDiligentLights(mdfuzz::scratch() / "diligent", false);
  });
}
