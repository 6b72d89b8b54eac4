// The scenario file and --set overrides: the defaults load; every malformed or out-of-range value
// is refused with one line naming the file (or the --set) and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <string>

#include "sim/config/yaml_config.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"

namespace corvus {
namespace {

using config::ConfigError;
using sim::load_earth_imaging_scenario;

std::string error_of(const std::vector<std::string>& overrides) {
  try {
    load_earth_imaging_scenario("", overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string error_of_text(const std::string& text) {
  try {
    sim::parse_earth_imaging_scenario(config::Document::parse(text, "bad.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace
}  // namespace corvus
namespace corvus::embedded {
std::optional<std::string_view> scenario_text(std::string_view name);
}
namespace corvus {
namespace {

std::string default_text() {
  return std::string(*embedded::scenario_text("earth_imaging.yaml"));
}

TEST(EarthImagingScenario, DefaultsCarryTheTableIIAndIIIValues) {
  const sim::EarthImagingScenario s = load_earth_imaging_scenario("", {});
  constexpr double deg = std::numbers::pi / 180.0;
  EXPECT_EQ(s.site.name, "boulder");
  EXPECT_DOUBLE_EQ(s.site.semi_major_axis_m, 13878e3);
  EXPECT_DOUBLE_EQ(s.eccentricity, 1e-5);
  EXPECT_DOUBLE_EQ(s.inclination_rad, 53.0 * deg);
  EXPECT_DOUBLE_EQ(s.raan_rad, 115.0 * deg);
  EXPECT_DOUBLE_EQ(s.arg_periapsis_rad, 5.0 * deg);
  EXPECT_DOUBLE_EQ(s.true_anomaly_rad, 240.0 * deg);
  EXPECT_EQ(s.epoch_utc, "2021-05-04T06:47:49Z");
  EXPECT_DOUBLE_EQ(s.mass_kg, 330.0);
  EXPECT_DOUBLE_EQ(s.battery_capacity_wh, 50.0);
  EXPECT_DOUBLE_EQ(s.panel_area_m2, 0.09);
  EXPECT_DOUBLE_EQ(s.panel_efficiency, 0.2);
  EXPECT_DOUBLE_EQ(s.wheel_max_speed_rad_s, 3000.0 * 2.0 * std::numbers::pi / 60.0);
  EXPECT_DOUBLE_EQ(s.decision_step_s, 180.0);
  EXPECT_DOUBLE_EQ(s.dynamics_step_s, 0.5);
  EXPECT_DOUBLE_EQ(s.control_period_s, 1.0);
  EXPECT_DOUBLE_EQ(s.disturbance_torque_n_m, 2e-4);
}

TEST(EarthImagingScenario, SetOverridesApply) {
  const auto s = load_earth_imaging_scenario(
      "", {"site=lunar", "imaging.mode_switch_failure_probability=0", "episode.steps=10"});
  EXPECT_EQ(s.site.central_body, "moon");
  EXPECT_DOUBLE_EQ(s.site.semi_major_axis_m, 3737.4e3);
  EXPECT_DOUBLE_EQ(s.mode_switch_failure_probability, 0.0);
  EXPECT_EQ(s.episode_steps, 10);
  const auto t = load_earth_imaging_scenario("", {"spacecraft.hub_dimensions_m=[1, 2, 3]"});
  EXPECT_DOUBLE_EQ(t.hub_dimensions_m[2], 3.0);
}

TEST(EarthImagingScenario, BadSetIsRefusedNamingIt) {
  EXPECT_NE(error_of({"spacecraft.mass=1"}).find("--set spacecraft.mass=1: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of({"nonsense"}).find("expected key.path=value"), std::string::npos);
  const std::string e = error_of({"spacecraft.mass_kg=heavy"});
  EXPECT_NE(e.find("--set spacecraft.mass_kg=heavy: spacecraft.mass_kg: expected a finite number"),
            std::string::npos)
      << e;
  EXPECT_NE(
      error_of({"spacecraft.mass_kg=-3"}).find("spacecraft.mass_kg: value -3 must be positive"),
      std::string::npos);
  EXPECT_NE(error_of({"spacecraft.mass_kg=.nan"}).find("expected a finite number"),
            std::string::npos);
  EXPECT_NE(error_of({"site=mars"}).find("site: 'mars' is not one of the keys of sites"),
            std::string::npos);
  EXPECT_NE(
      error_of({"orbit.inclination_deg=200"}).find("orbit.inclination_deg: value 200 is outside"),
      std::string::npos);
  EXPECT_NE(error_of({"episode.control_period_s=0.7"}).find("whole multiple of dynamics_step_s"),
            std::string::npos);
  EXPECT_NE(error_of({"imaging.image_a_interval_s=900"}).find("T_A must not exceed T_B"),
            std::string::npos);
  EXPECT_NE(error_of({"epoch_utc=2021-13-04T00:00:00Z"}).find("epoch_utc"), std::string::npos);
  EXPECT_NE(error_of({"spacecraft=3"}).find("is a section"), std::string::npos);
  EXPECT_NE(error_of({"spacecraft.hub_dimensions_m=[1, 2]"}).find("expected a list of 3 numbers"),
            std::string::npos);
  EXPECT_NE(error_of({"spacecraft.camera_boresight_b=[0, 0, 0]"}).find("non-zero direction"),
            std::string::npos);
  EXPECT_NE(error_of({"randomization.attitude=sideways"}).find("'sideways' is not one of"),
            std::string::npos);
}

TEST(EarthImagingScenario, BadFilesAreRefusedNamingFileAndKey) {
  std::string text = default_text();
  // Unknown key inside a section.
  std::string unknown = text;
  unknown.insert(unknown.find("  mass_kg:"), "  mass_kq: 1.0\n");
  EXPECT_NE(error_of_text(unknown).find("bad.yaml: spacecraft.mass_kq: unknown key"),
            std::string::npos)
      << error_of_text(unknown);
  // A missing required key.
  std::string missing = text;
  const auto at = missing.find("  mass_kg:");
  missing.erase(at, missing.find('\n', at) - at + 1);
  EXPECT_NE(error_of_text(missing).find("bad.yaml: spacecraft.mass_kg: missing required key"),
            std::string::npos)
      << error_of_text(missing);
  // Malformed YAML names the line.
  EXPECT_NE(error_of_text("scenario: [earth_imaging\n").find("bad.yaml: line"), std::string::npos);
  // Not a mapping.
  EXPECT_NE(error_of_text("- 1\n- 2\n").find("bad.yaml: the document is not a YAML mapping"),
            std::string::npos);
  // Wrong scenario name.
  std::string other = text;
  other.replace(other.find("scenario: earth_imaging"), 23, "scenario: low_thrust");
  EXPECT_NE(error_of_text(other).find("bad.yaml: scenario: expected 'earth_imaging'"),
            std::string::npos);
  // Unknown top-level key.
  EXPECT_NE(error_of_text(text + "extra_key: 1\n").find("bad.yaml: extra_key: unknown key"),
            std::string::npos);
  // A missing file names the file.
  try {
    load_earth_imaging_scenario("/nonexistent/corvus.yaml", {});
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/corvus.yaml: cannot open the file"),
              std::string::npos);
  }
}

TEST(EarthImagingScenario, EverySiteIsCheckedNotOnlyTheChosenOne) {
  std::string text = default_text();
  const auto pos = text.find("indian_ocean:");
  ASSERT_NE(pos, std::string::npos);
  std::string bad = text;
  const auto lat = bad.find("target_latitude_deg", pos);
  bad.replace(lat, 19, "target_latitude_dgr");
  EXPECT_NE(error_of_text(bad).find("sites.indian_ocean."), std::string::npos)
      << error_of_text(bad);
}

}  // namespace
}  // namespace corvus

// A key given twice in any mapping of any file we read is refused with both lines (yaml-cpp
// would keep the first silently), nested mappings and mappings inside sequences included.
TEST(YamlDocument, AKeyGivenTwiceIsRefusedNamingBothLines) {
  const auto refusal = [](const std::string& text) {
    try {
      corvus::config::Document::parse(text, "f.yaml");
    } catch (const corvus::config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal("a: 1\nb: 2\na: 3\n"), "f.yaml: a: duplicate key 'a' (line 3; first on line 1)");
  EXPECT_EQ(refusal("a:\n  x: 1\n  y: 2\n  x: 5\n"),
            "f.yaml: a.x: duplicate key 'x' (line 4; first on line 2)");
  EXPECT_EQ(refusal("nodes:\n  - {k: 1, k: 2}\n"),
            "f.yaml: nodes.0.k: duplicate key 'k' (line 2; first on line 2)");
  EXPECT_EQ(refusal("a: 1\nb: {a: 2}\n"), "accepted");  // the same name in another mapping
}

// Found by tests/fuzz (issue 18): each escaped the loaders as something other than a one-line
// ConfigError.
std::string section_refusal(const std::string& text, const std::string& section) {
  try {
    const corvus::config::Document doc = corvus::config::Document::parse(text, "f.yaml");
    const corvus::config::Section root(doc, doc.root(), "");
    if (section.empty()) {
      root.finish();
    } else {
      const corvus::config::Section s = root.section(section);
      (void)s.keys();
      s.finish();
    }
  } catch (const corvus::config::ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(YamlDocument, AComplexKeyIsRefusedNamingItsSectionAndLine) {
  // yaml-cpp's BadConversion escaped Section::keys() and Section::finish().
  EXPECT_EQ(section_refusal("sites:\n  ? [a, b]\n  : 1\n", "sites"),
            "f.yaml: sites: line 2: a key is not a plain string");
  EXPECT_EQ(section_refusal("? {a: 1}\n: 2\n", ""),
            "f.yaml: <root>: line 1: a key is not a plain string");
}

TEST(YamlDocument, ARefusalQuotingALineBreakStaysOneLine) {
  // A value, a key or a --set holding a line break or a control character is quoted escaped.
  EXPECT_EQ(section_refusal("\"a\\nb\": 1\n", ""), "f.yaml: a\\nb: unknown key");
  EXPECT_EQ(section_refusal("\"t\\tx\\u0001\": 1\n", ""), "f.yaml: t\\tx\\x01: unknown key");
  corvus::config::Document doc = corvus::config::Document::parse("a: {b: 1}\n", "f.yaml");
  try {
    doc.apply_set("a.c\r=2");
    FAIL() << "accepted";
  } catch (const corvus::config::ConfigError& e) {
    EXPECT_STREQ(e.what(), "--set a.c\\r=2: unknown key 'a.c\\r' in f.yaml");
  }
}

TEST(YamlDocument, AnAliasInsideTheNodeItNamesIsRefused) {
  // `&x [*x]` makes yaml-cpp build a node that contains itself: every walk of it overflowed the
  // stack (the duplicate-key check first).
  const auto refusal = [](const std::string& text) {
    try {
      corvus::config::Document::parse(text, "f.yaml");
    } catch (const corvus::config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal("scenario: &a [*a]\n"),
            "f.yaml: scenario.0: an alias refers to a node that contains it (line 1)");
  EXPECT_EQ(refusal("a: &m {b: [1, {c: *m}]}\n"),
            "f.yaml: a.b.1.c: an alias refers to a node that contains it (line 1)");
  // An alias of a sibling is a copy, not a cycle: accepted.
  EXPECT_EQ(refusal("a: &x [1, 2]\nb: [*x, *x]\n"), "accepted");
  corvus::config::Document doc = corvus::config::Document::parse("a: {b: 1}\n", "f.yaml");
  try {
    doc.apply_set("a.b=&y [*y]");
    FAIL() << "accepted";
  } catch (const corvus::config::ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "--set a.b=&y [*y]: a.b.0: an alias refers to a node that contains it (line 1)");
  }
}
