// The layers' rule (docs/architecture.md): core <- methods, core <- sim, {core, methods, sim} <- io
// <- apps. The CMake targets' link dependencies enforce it at link time; this test reads every
// include of the library and the apps so that a header that reaches the wrong way fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace {

const std::filesystem::path source_dir{EXMO_SOURCE_DIR};

//! What each layer may include, itself included.
const std::map<std::string, std::set<std::string>> allowed{
    {"core", {"core"}},
    {"methods", {"core", "methods"}},
    {"sim", {"core", "sim"}},
    {"io", {"core", "methods", "sim", "io"}},
};

//! The layer a library file belongs to, from its folder: src/<layer>/… or include/exmo/<layer>/….
std::string layer_of(const std::filesystem::path& file) {
  const auto relative = std::filesystem::relative(file, source_dir).generic_string();
  for (const auto& [layer, _] : allowed) {
    if (relative.starts_with("src/" + layer + "/") ||
        relative.starts_with("include/exmo/" + layer + "/")) {
      return layer;
    }
  }
  return {};
}

//! The quoted includes of a file, in order.
std::vector<std::string> includes_of(const std::filesystem::path& file) {
  static const std::regex include(R"re(^\s*#\s*include\s*"([^"]+)")re");
  std::vector<std::string> found;
  std::ifstream in(file);
  std::string line;
  std::smatch match;
  while (std::getline(in, line)) {
    if (std::regex_search(line, match, include)) found.push_back(match[1]);
  }
  return found;
}

//! The layer an include names: exmo/<layer>/… (public) or <layer>/… (a private header in src/).
std::string included_layer(const std::string& include) {
  for (const auto& [layer, _] : allowed) {
    if (include.starts_with("exmo/" + layer + "/") || include.starts_with(layer + "/")) {
      return layer;
    }
  }
  return {};
}

std::vector<std::filesystem::path> sources_under(const std::filesystem::path& directory) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(directory)) {
    const auto extension = entry.path().extension();
    if (entry.is_regular_file() && (extension == ".cpp" || extension == ".hpp")) {
      files.push_back(entry.path());
    }
  }
  return files;
}

}  // namespace

TEST(Layers, EveryLibraryFileLivesInALayer) {
  std::vector<std::filesystem::path> files = sources_under(source_dir / "src");
  for (const auto& file : sources_under(source_dir / "include" / "exmo")) files.push_back(file);
  ASSERT_GT(files.size(), 40u);
  for (const auto& file : files) {
    if (file == source_dir / "include" / "exmo" / "exmo.hpp") continue;  // the umbrella
    EXPECT_FALSE(layer_of(file).empty()) << file << " is in no layer's folder";
  }
}

TEST(Layers, IncludesRunOneWay) {
  int checked = 0;
  std::vector<std::filesystem::path> files = sources_under(source_dir / "src");
  for (const auto& file : sources_under(source_dir / "include" / "exmo")) files.push_back(file);
  for (const auto& file : files) {
    const std::string layer = layer_of(file);
    if (layer.empty()) continue;
    for (const std::string& include : includes_of(file)) {
      const std::string target = included_layer(include);
      EXPECT_FALSE(target.empty() && include.starts_with("exmo/"))
          << file << " includes " << include << ", which is in no layer";
      if (target.empty()) continue;
      ++checked;
      EXPECT_TRUE(allowed.at(layer).contains(target))
          << file << " (" << layer << ") includes " << include << " (" << target << ")";
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Layers, PublicHeadersIncludeNoPrivateOnes) {
  for (const auto& file : sources_under(source_dir / "include" / "exmo")) {
    for (const std::string& include : includes_of(file)) {
      EXPECT_TRUE(include.starts_with("exmo/")) << file << " includes private " << include;
    }
  }
}

TEST(Layers, TheAppsUseOnlyThePublicApi) {
  for (const auto& file : sources_under(source_dir / "apps")) {
    for (const std::string& include : includes_of(file)) {
      // The app's own headers, found from the app's folder.
      const bool own = std::filesystem::exists(source_dir / "apps" / "exmo" / include);
      EXPECT_TRUE(own || include.starts_with("exmo/"))
          << file << " includes " << include << ", not part of the public API";
    }
  }
}

TEST(Layers, TheCheckCatchesAWrongWayInclude) {
  // The rule itself, on the cases that must fail: a core file reaching up, methods reaching
  // sideways into sim.
  EXPECT_FALSE(allowed.at("core").contains(included_layer("exmo/methods/plan.hpp")));
  EXPECT_FALSE(allowed.at("methods").contains(included_layer("exmo/sim/simulation.hpp")));
  EXPECT_FALSE(allowed.at("sim").contains(included_layer("io/yaml_reader.hpp")));
  EXPECT_TRUE(allowed.at("io").contains(included_layer("methods/planning.hpp")));
  EXPECT_EQ(layer_of(source_dir / "src" / "methods" / "ptp1.cpp"), "methods");
}
