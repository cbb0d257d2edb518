// md-indep-render SAMPLE OUT [--size N] [--lights N] [--max-zenith DEG] [--near-field-mm D]
//                 [--layout diligent16|lp16|lp8] [--no-shadows] [--noise-full-well E] [--seed S]
// Renders one sample of the independent test renderer (tests/indep/indep_render.hpp) to OUT.
#include <cstdlib>
#include <iostream>
#include <string>

#include "indep_render.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: md-indep-render coin|banknote|sphere OUT [--size N] [--lights N] [--min-zenith DEG] [--max-zenith DEG]\n"
                 "       [--near-field-mm D] [--layout diligent16|lp16|lp8] [--no-shadows] [--noise-full-well E] [--seed S]\n";
    return 2;
  }
  const std::string sample = argv[1], out = argv[2];
  int size = 128, lights = 96;
  double minZen = 8, maxZen = 60, near = 0;
  indep::Layout layout = indep::Layout::Diligent16;
  indep::RenderOptions o;
  try {
    for (int i = 3; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--size") size = std::stoi(next());
      else if (a == "--lights") lights = std::stoi(next());
      else if (a == "--min-zenith") minZen = std::stod(next());
      else if (a == "--max-zenith") maxZen = std::stod(next());
      else if (a == "--near-field-mm") near = std::stod(next());
      else if (a == "--no-shadows") o.cast_shadows = false;
      else if (a == "--noise-full-well") o.noise_full_well = std::stod(next());
      else if (a == "--seed") o.seed = unsigned(std::stoul(next()));
      else if (a == "--layout") {
        const std::string l = next();
        if (l == "diligent16") layout = indep::Layout::Diligent16;
        else if (l == "lp16") layout = indep::Layout::Lp16;
        else if (l == "lp8") layout = indep::Layout::Lp8;
        else throw std::invalid_argument("unknown layout " + l);
      } else throw std::invalid_argument("unknown option " + a);
    }
    const indep::Scene s = indep::makeScene(sample, size, o.seed);
    const auto L = indep::ringLights(lights, minZen, maxZen, near, o.seed);
    const auto imgs = indep::renderLinear(s, L, o);
    const auto rep = indep::writeCapture(out, s, L, imgs, layout, o);
    std::cout << sample << " " << size << "^2, " << rep.images << " lights -> " << out << " (saturated "
              << 100 * rep.saturated_fraction << " %)\n";
  } catch (const std::exception& e) {
    std::cerr << "md-indep-render: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
