// Reading a 100,000-face LandXML TIN and cutting its profile by the arm plane (target: under
// 50 ms together), on a file written once into the temporary folder.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>

#include "exmo/exmo.hpp"

namespace {

//! A 225 x 225 grid of 2 m cells (100,352 faces) on a national grid's coordinates, jittered, with
//! random elevations and diagonals, as a surveyed design's TIN would be.
std::filesystem::path tin_file() {
  const auto file = std::filesystem::temp_directory_path() / "exmo-bench-tin-100k.xml";
  std::ofstream out(file);
  out << "<?xml version=\"1.0\"?>\n<LandXML version=\"1.2\">\n<Units><Metric "
         "linearUnit=\"meter\"/></Units>\n<Surfaces><Surface name=\"Subgrade\"><Definition "
         "surfType=\"TIN\">\n<Pnts>\n";
  constexpr int n = 225;
  std::mt19937 random(1);
  std::uniform_real_distribution<double> jitter(-0.4, 0.4), elevation(98.0, 102.0), coin(0, 1);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      out << fmt::format("<P id=\"{}\">{:.4f} {:.4f} {:.4f}</P>\n", i * n + j + 1,
                         5000000.0 + 2.0 * j + jitter(random), 500000.0 + 2.0 * i + jitter(random),
                         elevation(random));
    }
  }
  out << "</Pnts>\n<Faces>\n";
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j + 1, b = a + 1, c = a + n, d = c + 1;
      if (coin(random) < 0.5) {
        out << fmt::format("<F>{} {} {}</F>\n<F>{} {} {}</F>\n", a, c, d, a, d, b);
      } else {
        out << fmt::format("<F>{} {} {}</F>\n<F>{} {} {}</F>\n", a, c, b, b, c, d);
      }
    }
  }
  out << "</Faces>\n</Definition></Surface></Surfaces>\n</LandXML>\n";
  return file;
}

void BM_LandXmlReadAndCut100k(benchmark::State& state) {
  static const std::filesystem::path file = tin_file();
  // From the grid's centre, diagonally across it.
  const exmo::SitePose pose{500225.0, 5000225.0, 102.5, 37.0 * std::numbers::pi / 180.0};
  std::size_t faces = 0, vertices = 0;
  for (auto _ : state) {
    const exmo::DesignSurface surface = exmo::load_landxml_surface(file, "Subgrade");
    const exmo::DesignProfile profile = exmo::cut_profile(surface, pose);
    faces = surface.faces.size();
    vertices = profile.runs.empty() ? 0 : profile.runs.front().points.size();
    benchmark::DoNotOptimize(profile);
  }
  state.counters["faces"] = static_cast<double>(faces);
  state.counters["profile_vertices"] = static_cast<double>(vertices);
}
BENCHMARK(BM_LandXmlReadAndCut100k)->Unit(benchmark::kMillisecond);

void BM_CutProfile100k(benchmark::State& state) {
  static const exmo::DesignSurface surface = exmo::load_landxml_surface(tin_file(), "Subgrade");
  const exmo::SitePose pose{500225.0, 5000225.0, 102.5, 37.0 * std::numbers::pi / 180.0};
  for (auto _ : state) benchmark::DoNotOptimize(exmo::cut_profile(surface, pose));
}
BENCHMARK(BM_CutProfile100k)->Unit(benchmark::kMillisecond);

}  // namespace
