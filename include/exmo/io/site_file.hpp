// The machine on a site (docs/formats.md "Site"): a program's `site` block, and the design and
// existing-ground profiles it gives in the machine's arm plane.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "exmo/core/design_profile.hpp"
#include "exmo/core/site.hpp"

namespace exmo {

//! The `site` block of YAML or JSON text (the other top-level keys are the program's, not read
//! here); a relative `design` path is relative to `base_directory`. Throws ProgramError naming
//! `origin`, the line and the key: a missing or unknown key, a quantity without its unit's kind,
//! an empty surface name, or a design file that does not exist.
Site parse_site(const std::string& text, const std::filesystem::path& base_directory,
                const std::string& origin = "program");

//! A site's design profile and, when it names one, its existing ground's, in the machine frame.
struct SiteProfiles {
  DesignProfile design;
  std::optional<DesignProfile> existing;
};

//! Reads the site's surfaces from its LandXML file (one read) and cuts them by its arm plane.
//! Throws LandXmlError for the file, and exmo::Error when the plane does not cross the design.
SiteProfiles cut_site_profiles(const Site& site);

}  // namespace exmo
