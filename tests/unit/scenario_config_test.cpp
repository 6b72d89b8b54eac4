// The scenario file and --set overrides: the defaults load; every malformed or out-of-range value
// is refused with one line naming the file (or the --set) and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "sim/config/yaml_config.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"
#include "sim/scenarios/small_body_scenario.hpp"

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
  EXPECT_EQ(refusal("a: 1\nb: 2\na: 3\n"),
            "f.yaml: a: duplicate key 'a' (line 3; first on line 1)");
  EXPECT_EQ(refusal("a:\n  x: 1\n  y: 2\n  x: 5\n"),
            "f.yaml: a.x: duplicate key 'x' (line 4; first on line 2)");
  EXPECT_EQ(refusal("nodes:\n  - {k: 1, k: 2}\n"),
            "f.yaml: nodes.0.k: duplicate key 'k' (line 2; first on line 2)");
  EXPECT_EQ(refusal("a: 1\nb: {a: 2}\n"), "accepted");  // the same name in another mapping
}

// Huge or hostile YAML (issue 18): every text corvus reads goes through config::parse_yaml, which
// refuses it with one line naming the source before yaml-cpp builds (or a walk expands) a tree.
namespace {

std::string parse_refusal(const std::string& text, const std::string& source = "f.yaml") {
  try {
    corvus::config::Document::parse(text, source);
  } catch (const corvus::config::ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

// Nine levels of nine aliases: 9^9 = 387,420,489 leaves when expanded (477 bytes).
std::string alias_bomb() {
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 9; ++i) {
    const std::string prev = "*a" + std::to_string(i - 1);
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int j = 0; j < 9; ++j) text += (j ? ", " : "") + prev;
    text += "]\n";
  }
  return text;
}

const std::string kAliasRefused =
    ": a YAML alias (*name): corvus files take no anchors or aliases (an alias shares its node, "
    "so it would expand on every walk and a --set of one key would change the other)";

}  // namespace

TEST(YamlDocument, AnAliasBombIsRefusedAtItsFirstAlias) {
  EXPECT_EQ(parse_refusal(alias_bomb(), "bomb.yaml"), "bomb.yaml: line 2" + kAliasRefused);
  // One alias is enough: it would share the node between the two keys.
  EXPECT_EQ(parse_refusal("a: &x {k: 1}\nb: *x\n"), "f.yaml: line 2" + kAliasRefused);
  // In a --set value too (the scenario loader's overrides).
  try {
    corvus::sim::load_earth_imaging_scenario("", {"spacecraft.hub_dimensions_m=[&a 1, *a, 1]"});
    FAIL() << "accepted";
  } catch (const corvus::config::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--set spacecraft.hub_dimensions_m=[&a 1, *a, 1]: line 1" + kAliasRefused);
  }
  // An anchor alone shares nothing and is read as its value.
  EXPECT_EQ(parse_refusal("a: &x 1\n"), "accepted");
}

TEST(YamlDocument, TheNodeBudgetIsCountedBeforeATreeIsBuilt) {
  using corvus::config::kMaxYamlNodes;
  ASSERT_EQ(kMaxYamlNodes, 100000u);
  // The root mapping, the key, the list and its numbers: exactly the budget, then one more.
  const auto list_of = [](std::size_t numbers) {
    std::string text = "a:\n";
    for (std::size_t i = 0; i < numbers; ++i) text += "- 0\n";
    return text;
  };
  EXPECT_EQ(parse_refusal(list_of(kMaxYamlNodes - 3)), "accepted");
  EXPECT_EQ(parse_refusal(list_of(kMaxYamlNodes - 2)),
            "f.yaml: YAML has more than 100000 nodes (the limit of a corvus file)");
  // The characters of flow collections are counted on the raw text, comments included: yaml-cpp
  // queues a flow collection's tokens before the node count sees them.
  EXPECT_EQ(parse_refusal("# " + std::string(299999, ',') + "\na: 1\n"), "accepted");
  EXPECT_EQ(parse_refusal("# " + std::string(300000, ',') + "\na: 1\n"),
            "f.yaml: YAML has more than 300000 of the characters [ ] { } , : (the limit of a "
            "corvus file)");
}

TEST(YamlDocument, DeepNestingIsRefusedNamingTheLine) {
  // The root mapping is level 1: 63 lists inside it reach the limit of 64.
  EXPECT_EQ(parse_refusal("a: " + std::string(63, '[') + std::string(63, ']') + "\n"), "accepted");
  EXPECT_EQ(parse_refusal("a: " + std::string(64, '[') + std::string(64, ']') + "\n"),
            "f.yaml: line 1: YAML nested deeper than 64 levels");
  EXPECT_EQ(parse_refusal("x: 1\na: " + std::string(100000, '[') + std::string(100000, ']')),
            "f.yaml: line 2: YAML nested deeper than 64 levels");
  std::string block;  // block mappings, one level per line
  for (int i = 0; i < 70; ++i) block += std::string(static_cast<std::size_t>(i), ' ') + "k:\n";
  EXPECT_EQ(parse_refusal(block), "f.yaml: line 65: YAML nested deeper than 64 levels");
}

TEST(YamlDocument, AFileOverTheSizeLimitIsRefusedBeforeItIsRead) {
  ASSERT_EQ(corvus::config::kMaxYamlBytes, 16u * 1024u * 1024u);
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "corvus_scenario_config_test_huge.yaml";
  {
    std::ofstream out(file);  // sparse: no block is written
  }
  std::filesystem::resize_file(file, corvus::config::kMaxYamlBytes + 1);
  std::string error;
  try {
    corvus::sim::load_earth_imaging_scenario(file.string(), {});
  } catch (const corvus::config::ConfigError& e) {
    error = e.what();
  }
  std::filesystem::remove(file);
  EXPECT_EQ(error, file.string() +
                       ": the file is 16777217 bytes; YAML files are limited to 16777216 bytes "
                       "(16 MiB)");
  // A device with no size is read up to the limit only.
  try {
    corvus::config::Document::load_file("/dev/zero");
    FAIL() << "accepted";
  } catch (const corvus::config::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "/dev/zero: more than 16777216 bytes; YAML files are limited to 16777216 bytes "
              "(16 MiB)");
  }
}

TEST(YamlDocument, EchoedTextIsCutAt80Characters) {
  using corvus::config::excerpt;
  EXPECT_EQ(excerpt("mass_kg"), "mass_kg");
  EXPECT_EQ(excerpt(std::string(80, 'k')), std::string(80, 'k'));
  EXPECT_EQ(excerpt(std::string(81, 'k')), std::string(80, 'k') + "\u2026 (81 characters)");
  EXPECT_EQ(excerpt("a\nb\tc\\d\x01"), "a\\nb\\tc\\\\d\\x01");  // one line, unambiguous
  // UTF-8: characters, not bytes, and never half of one.
  std::string accents;
  for (int i = 0; i < 100; ++i) accents += "\u00e9";
  std::string first80;
  for (int i = 0; i < 80; ++i) first80 += "\u00e9";
  EXPECT_EQ(excerpt(accents), first80 + "\u2026 (100 characters)");

  // A 100,000-character key of a scenario file: the unknown-key refusal shows 80 of them.
  std::string text(*corvus::embedded::scenario_text("earth_imaging.yaml"));
  const std::string key(100000, 'k');
  text += "? " + key + "\n: 1\n";  // an explicit key: an implicit one is at most 1024 characters
  std::string error;
  try {
    corvus::sim::parse_earth_imaging_scenario(corvus::config::Document::parse(text, "bad.yaml"));
  } catch (const corvus::config::ConfigError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, "bad.yaml: " + std::string(80, 'k') + "\u2026 (100000 characters): unknown key");
  EXPECT_LT(error.size(), 200u);
  // The same key given twice, and a 100,000-character value where a choice is expected.
  const std::string twice = parse_refusal("? " + key + "\n: 1\n? " + key + "\n: 2\n");
  EXPECT_EQ(twice, "f.yaml: " + std::string(80, 'k') +
                       "\u2026 (100000 characters): duplicate key '" + std::string(80, 'k') +
                       "\u2026 (100000 characters)' (line 3; first on line 1)");
  try {
    corvus::sim::load_earth_imaging_scenario("", {"randomization.attitude=" + key});
    FAIL() << "accepted";
  } catch (const corvus::config::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_LT(m.size(), 400u) << m.size();
    EXPECT_NE(m.find("randomization.attitude: '" + std::string(80, 'k') +
                     "\u2026 (100000 characters)' is not one of: uniform, identity"),
              std::string::npos)
        << m.substr(0, 300);
  }
}

// Physically impossible scenarios (issue 18): refused at load, naming the key and saying why.
namespace {

template <typename Load>
std::string refusal_of(Load load, const std::vector<std::string>& overrides) {
  try {
    load("", overrides);
  } catch (const corvus::config::ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST(PhysicalScenario, EarthImagingOrbitsMustClearTheirBody) {
  const auto refused = [](const std::vector<std::string>& o) {
    return refusal_of(corvus::sim::load_earth_imaging_scenario, o);
  };
  // a(1 - e) = 6000 km x (1 - 1e-5) = 5999.94 km, below WGS-84's 6378.137 km.
  EXPECT_EQ(refused({"sites.boulder.semi_major_axis_km=6000"}),
            "--set sites.boulder.semi_major_axis_km=6000: sites.boulder.semi_major_axis_km: "
            "periapsis 5999.94 km (a(1 - e) with orbit.eccentricity 1e-05) is not above the "
            "Earth's radius 6378.137 km: the orbit passes through the Earth");
  // A site not flown is checked too: 1700 km x (1 - 1e-5) = 1699.983 km < 1737.4 km.
  EXPECT_EQ(refused({"sites.lunar.semi_major_axis_km=1700"}),
            "--set sites.lunar.semi_major_axis_km=1700: sites.lunar.semi_major_axis_km: "
            "periapsis 1699.983 km (a(1 - e) with orbit.eccentricity 1e-05) is not above the "
            "Moon's radius 1737.4 km: the orbit passes through the Moon");
  // The eccentricity lowers every site's periapsis: 13878 km x 0.4 = 5551.2 km.
  EXPECT_EQ(refused({"orbit.eccentricity=0.6"}),
            "earth_imaging.yaml: sites.boulder.semi_major_axis_km: periapsis 5551.2 km (a(1 - e) "
            "with orbit.eccentricity 0.6) is not above the Earth's radius 6378.137 km: the orbit "
            "passes through the Earth");
  // Refused before (kept): open orbits, non-positive masses and capacities, latitudes beyond 90.
  EXPECT_EQ(refused({"orbit.eccentricity=1"}),
            "--set orbit.eccentricity=1: orbit.eccentricity: value 1 is outside [0, 0.99]");
  EXPECT_EQ(refused({"spacecraft.mass_kg=0"}),
            "--set spacecraft.mass_kg=0: spacecraft.mass_kg: value 0 must be positive");
  EXPECT_EQ(refused({"spacecraft.battery_capacity_wh=-5"}),
            "--set spacecraft.battery_capacity_wh=-5: spacecraft.battery_capacity_wh: value -5 "
            "must be positive");
  EXPECT_EQ(refused({"reaction_wheels.spin_inertia_kg_m2=0"}),
            "--set reaction_wheels.spin_inertia_kg_m2=0: reaction_wheels.spin_inertia_kg_m2: "
            "value 0 must be positive");
  EXPECT_EQ(refused({"spacecraft.nominal_power_w=-1"}),
            "--set spacecraft.nominal_power_w=-1: spacecraft.nominal_power_w: value -1 is outside "
            "[0, 10000]");
  EXPECT_EQ(refused({"sites.boulder.target_latitude_deg=91"}),
            "--set sites.boulder.target_latitude_deg=91: sites.boulder.target_latitude_deg: value "
            "91 is outside [-90, 90]");
  EXPECT_EQ(
      refused({"randomization.charge_fraction_min=0.9", "randomization.charge_fraction_max=0.5"}),
      "--set randomization.charge_fraction_min=0.9: randomization.charge_fraction_min: "
      "exceeds charge_fraction_max");
  EXPECT_EQ(refused({"randomization.charge_fraction_max=1.2"}),
            "--set randomization.charge_fraction_max=1.2: randomization.charge_fraction_max: value "
            "1.2 is outside [0, 1]");
}

TEST(PhysicalScenario, SmallBodyAsteroidAndStartsMustBePossible) {
  const auto refused = [](const std::vector<std::string>& o) {
    return refusal_of(corvus::sim::load_small_body_scenario, o);
  };
  // 0.004 AU x (1 - 0.016975) = 0.0039321 AU; the Sun's 696,000 km = 0.004652473 AU.
  EXPECT_EQ(refused({"asteroid.semi_major_axis_au=0.004"}),
            "--set asteroid.semi_major_axis_au=0.004: asteroid.semi_major_axis_au: perihelion "
            "0.0039321 AU (a(1 - e)) is not above the Sun's radius 0.004652473 AU: the orbit "
            "passes through the Sun");
  // 5000 m^3/s^2 / 6.6743e-11 / (4/3 pi 250^3 m^3) = 1,144,605 kg/m^3 (Bennu's 4.892: 1,118).
  EXPECT_EQ(refused({"asteroid.gravitational_parameter_m3_s2=5000"}),
            "--set asteroid.gravitational_parameter_m3_s2=5000: "
            "asteroid.gravitational_parameter_m3_s2: bulk density 1144605 kg/m^3 (mu / G in a "
            "sphere of radius_m 250 m) is above osmium's 22590 kg/m^3, the densest element");
  EXPECT_EQ(refused({"asteroid.gravitational_parameter_m3_s2=98"}), "accepted");  // 22,434 kg/m^3
  EXPECT_EQ(refused({"waypoints.radius_m=200"}),
            "--set waypoints.radius_m=200: waypoints.radius_m: must be outside the asteroid: 200 m "
            "is not above asteroid.radius_m 250 m");
  // sqrt(3) x 300 m = 519.6152 m: 750 m - 519.6 m = 230.4 m, inside the 250-m asteroid.
  EXPECT_EQ(refused({"randomization.position_offset_m=300"}),
            "--set randomization.position_offset_m=300: randomization.position_offset_m: a start "
            "up to 519.6152 m (sqrt(3) x the offset) from its waypoint (waypoints.radius_m 750 m) "
            "can be inside the asteroid (asteroid.radius_m 250 m)");
  EXPECT_EQ(refused({"randomization.position_offset_m=288"}),
            "accepted");  // 498.8 m: 251.2 m from the centre
  // Refused before (kept): open asteroid orbits, non-positive mass and capacities.
  EXPECT_EQ(refused({"asteroid.eccentricity=1.2"}),
            "--set asteroid.eccentricity=1.2: asteroid.eccentricity: value 1.2 is outside [0, "
            "0.99]");
  EXPECT_EQ(refused({"power.battery_capacity_wh=0"}),
            "--set power.battery_capacity_wh=0: power.battery_capacity_wh: value 0 must be "
            "positive");
  EXPECT_EQ(refused({"data.buffer_capacity_gb=-1"}),
            "--set data.buffer_capacity_gb=-1: data.buffer_capacity_gb: value -1 is outside "
            "[1e-06, 1e+06]");
  EXPECT_EQ(refused({"spacecraft.dimensions_m=[1, 0, 1]"}),
            "--set spacecraft.dimensions_m=[1, 0, 1]: spacecraft.dimensions_m: every dimension "
            "must be positive");
}

TEST(PhysicalScenario, LowThrustPlanetsMustBeOnClosedOrbitsOutsideTheSun) {
  const auto refused = [](const std::vector<std::string>& o) {
    return refusal_of(corvus::sim::load_low_thrust_scenario, o);
  };
  EXPECT_EQ(refused({"transfer.earth_position_km=[1000, 0, 0]"}),
            "--set transfer.earth_position_km=[1000, 0, 0]: transfer.earth_position_km: |r| = "
            "1000 km is not above the Sun's radius 696000 km: the Earth would be inside it");
  // |r_earth| = 149,868,118 km; sqrt(2 x 132712440018 / |r|) = 42.08392 km/s.
  EXPECT_EQ(refused({"transfer.earth_velocity_km_s=[0, 0, 50]"}),
            "--set transfer.earth_velocity_km_s=[0, 0, 50]: transfer.earth_velocity_km_s: speed 50 "
            "km/s is not below the Sun's escape speed 42.08392 km/s at |r| = 149868118 km: the "
            "orbit of the Earth would be open (e >= 1)");
  // At rest, Mars falls straight in: the perihelion of a radial orbit is the Sun's centre.
  EXPECT_EQ(refused({"transfer.mars_velocity_km_s=[0, 0, 0]"}),
            "--set transfer.mars_velocity_km_s=[0, 0, 0]: transfer.mars_velocity_km_s: the orbit "
            "through this state has its perihelion at 0 km, not above the Sun's radius 696000 "
            "km: Mars would fall into the Sun");
  EXPECT_EQ(refused({"transfer.initial_mass_kg=0"}),
            "--set transfer.initial_mass_kg=0: transfer.initial_mass_kg: value 0 must be positive");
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
            "f.yaml: sites: line 2: a key that is not a plain string (a list, a mapping or empty)");
  EXPECT_EQ(section_refusal("? {a: 1}\n: 2\n", ""),
            "f.yaml: <root>: line 1: a key that is not a plain string (a list, a mapping or empty)");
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
  // stack (the duplicate-key check first). Every alias is refused before a tree is built.
  const auto refusal = [](const std::string& text) {
    try {
      corvus::config::Document::parse(text, "f.yaml");
    } catch (const corvus::config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string why =
      "a YAML alias (*name): corvus files take no anchors or aliases (an alias shares its node, "
      "so it would expand on every walk and a --set of one key would change the other)";
  EXPECT_EQ(refusal("scenario: &a [*a]\n"), "f.yaml: line 1: " + why);
  EXPECT_EQ(refusal("a: &m {b: [1, {c: *m}]}\n"), "f.yaml: line 1: " + why);
  EXPECT_EQ(refusal("a: &x [1, 2]\nb: [*x, *x]\n"), "f.yaml: line 2: " + why);
  corvus::config::Document doc = corvus::config::Document::parse("a: {b: 1}\n", "f.yaml");
  try {
    doc.apply_set("a.b=&y [*y]");
    FAIL() << "accepted";
  } catch (const corvus::config::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "--set a.b=&y [*y]: line 1: " + why);
  }
}
