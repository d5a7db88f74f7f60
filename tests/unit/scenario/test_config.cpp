// Scenario loading and validation (docs/design.md §5): every class of bad config gives one message that
// names the file, the line, the key path and what is expected; the CLI exits with code 2.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/scenario/config.hpp"
#include "tests/unit/test_config_error.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

namespace {

// 1-based line of the first line of `file` containing `needle`.
int line_of(const std::string& file, const std::string& needle) {
  std::ifstream in(file);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find(needle) != std::string::npos) return n;
  }
  ADD_FAILURE() << needle << " not in " << file;
  return -1;
}

std::string config_error(const std::string& path, const std::vector<std::string>& overrides = {}) {
  return test::config_error_of([&] { load_scenario(path, overrides); }, path);
}

struct BadCase {
  const char* fixture;
  const char* line_needle;  // locates the expected line number in the fixture
  const char* expected;     // the rest of the message: key path, what is expected, what was given
};

const BadCase kBad[] = {
    {"unknown_key", "inertai:",
     "plant.inertai: unknown key, did you mean 'inertia'? (expected one of: current_limit, disturbance, inertia, initial, sensor, "
     "substeps, torque_constant, watchdog_samples)"},
    {"wrong_type", "torque_constant: fast", "plant.torque_constant: expected a number in [1e-09, 1e+06], got 'fast'"},
    // missing key: the line is that of the plant mapping (its first key)
    {"missing_key", "torque_constant:", "plant.inertia: required key is missing (expected a number in [1e-09, 1e+06])"},
    {"nonpositive_inertia", "inertia: 0.0", "plant.inertia: expected a number in [1e-09, 1e+06], got '0.0'"},
    {"negative_sample_time", "sample_time:", "sample_time: expected a number in [1e-07, 10], got '-1.0e-4'"},
    {"alpha_and_nominal_inertia", "alpha: 1.0",
     "controller.alpha: expected exactly one of nominal_inertia and alpha (both given), got '1.0'"},
    {"negative_bandwidth", "bandwidth: -5", "controller.dob.bandwidth: expected a number in (0, 1e+10] (bandwidth*sample_time <= 1e6), got '-5'"},
    {"fraction_too_large", "command_delay:",
     "network.command_delay.fraction: expected a number in [0, 1), got '1.0'"},
    {"bad_enum", "variant: papr", "controller.dob.variant: expected one of paper | time_aligned | off, got 'papr'"},
};

}  // namespace

TEST(Config, PaperScenariosLoad) {
  const Scenario s = test::paper_scenario("fig6_regulation.yaml");
  EXPECT_EQ(s.name, "fig6-regulation");
  EXPECT_EQ(s.sample_time, 1e-4);
  EXPECT_EQ(s.samples(), 10000);
  EXPECT_EQ(s.plant.inertia, 0.003);
  EXPECT_EQ(s.plant.torque_constant, 0.25);
  EXPECT_FALSE(s.plant.current_limit.has_value());
  ASSERT_EQ(s.plant.disturbance.load_steps.size(), 1u);
  EXPECT_EQ(s.plant.disturbance.load_steps[0].time, 0.5);
  EXPECT_EQ(s.plant.disturbance.load_steps[0].torque, 0.2);
  EXPECT_EQ(s.plant.disturbance.friction.coulomb, 0.05);
  EXPECT_EQ(s.plant.disturbance.friction.coulomb_velocity, 0.01);
  EXPECT_EQ(s.plant.disturbance.friction.viscous, 0.002);
  EXPECT_DOUBLE_EQ(s.alpha(), 1.0);
  EXPECT_DOUBLE_EQ(s.controller.nominal_inertia, 0.003);
  EXPECT_EQ(s.controller.dob_bandwidth, 1000.0);
  EXPECT_EQ(s.controller.dob_variant, DobVariant::paper);
  EXPECT_EQ(s.controller.kp, 1000.0);
  EXPECT_EQ(s.controller.kd, 25.0);
  EXPECT_NEAR(s.x(), 0.1, 1e-15);
  EXPECT_NEAR(test::paper_scenario("fig6_regulation_g15000.yaml").x(), 1.5, 1e-12);
  EXPECT_NEAR(test::paper_scenario("fig6_regulation_g22000.yaml").x(), 2.2, 1e-12);
  EXPECT_NEAR(test::paper_scenario("fig6_regulation_alpha005.yaml").alpha(), 0.05, 1e-15);
  const Scenario f5 = test::paper_scenario("fig5.yaml");
  EXPECT_EQ(f5.sample_time, 1e-3);
  EXPECT_EQ(f5.controller.kd, 250.0);
  EXPECT_EQ(f5.controller.dob_bandwidth, 750.0);
  EXPECT_EQ(f5.samples(), 1000);
}

TEST(Config, AlphaResolvesNominalInertia) {
  // J_mn = α·J_m·K_τn/K_τ
  const Scenario s = test::paper_scenario("fig6_regulation.yaml",
                                          {"controller.alpha=0.5", "controller.nominal_torque_constant=0.2"});
  EXPECT_DOUBLE_EQ(s.controller.nominal_inertia, 0.5 * 0.003 * 0.2 / 0.25);
  EXPECT_DOUBLE_EQ(s.alpha(), 0.5);
  // nominal_inertia instead of alpha
  const Scenario t = test::paper_scenario("fig6_regulation.yaml",
                                          {"controller.alpha=null", "controller.nominal_inertia=0.006"});
  EXPECT_DOUBLE_EQ(t.alpha(), 2.0);
}

TEST(Config, OverridesSetAnyKey) {
  const Scenario s = test::paper_scenario(
      "fig6_regulation.yaml",
      {"plant.disturbance.load_steps=[]", "plant.current_limit=3.5", "network.command_delay.fraction=0.25",
       "controller.reference={type: sine, amplitude: 0.5, frequency: 2}", "plant.sensor.velocity_bandwidth=null",
       "controller.dob.variant=time_aligned", "duration=0.5", "network.loss.model=gilbert_elliott"});
  EXPECT_TRUE(s.plant.disturbance.load_steps.empty());
  EXPECT_EQ(*s.plant.current_limit, 3.5);
  EXPECT_EQ(s.network.command_delay.fraction, 0.25);
  EXPECT_EQ(s.controller.reference.type, ReferenceType::sine);
  EXPECT_EQ(s.controller.reference.amplitude, 0.5);
  EXPECT_EQ(s.controller.reference.frequency, 2.0);
  EXPECT_EQ(s.controller.dob_variant, DobVariant::time_aligned);
  EXPECT_EQ(s.samples(), 5000);
  EXPECT_EQ(s.network.loss.model, LossModel::gilbert_elliott);
}

TEST(Config, EveryBadConfigClassNamesFileLineKeyAndRange) {
  for (const BadCase& c : kBad) {
    const std::string path = test::fixture(std::string(c.fixture) + ".yaml");
    const std::string want = path + ":" + std::to_string(line_of(path, c.line_needle)) + ": " + c.expected;
    EXPECT_EQ(config_error(path), want) << c.fixture;
  }
}

TEST(Config, YamlSyntaxErrorNamesFileAndLine) {
  const std::string path = test::fixture("syntax_error.yaml");
  const std::string msg = config_error(path);
  EXPECT_EQ(msg.rfind(path + ":", 0), 0u) << msg;
  EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
  // The parser stops at or after the unterminated flow mapping.
  const int line = std::stoi(msg.substr(path.size() + 1));
  EXPECT_GE(line, line_of(path, "pd: {kp"));
}

TEST(Config, BadOverrides) {
  const std::string cfg = test::paper("fig6_regulation.yaml");
  EXPECT_EQ(config_error(cfg, {"foo"}), "--set foo: expected key.path=value");
  EXPECT_EQ(config_error(cfg, {"=3"}), "--set =3: expected key.path=value");
  EXPECT_EQ(config_error(cfg, {"plant..inertia=1"}),
            "--set plant..inertia=1: empty component in key path 'plant..inertia'");
  EXPECT_EQ(config_error(cfg, {"name.x=1"}), "--set name.x=1: 'name' is not a mapping, cannot set 'name.x'");
  EXPECT_EQ(config_error(cfg, {"plant.inertia=-1"}), "--set plant.inertia: plant.inertia: expected a number in [1e-09, 1e+06], got '-1'");
  EXPECT_EQ(config_error(cfg, {"controller.dob.bandwidth=-5"}),
            "--set controller.dob.bandwidth: controller.dob.bandwidth: expected a number in (0, 1e+10] (bandwidth*sample_time <= 1e6), got '-5'");
  EXPECT_EQ(config_error(cfg, {"plant.bogus=1"}).rfind("--set plant.bogus: plant.bogus: unknown key", 0), 0u);
  // alpha comes from the file, nominal_inertia from --set: the message names the --set and alpha's line.
  EXPECT_EQ(config_error(cfg, {"controller.nominal_inertia=0.003"}),
            "--set controller.nominal_inertia: controller.nominal_inertia: expected exactly one of nominal_inertia and "
            "alpha (both given), got '0.003' (alpha is given at " + cfg + ":" + std::to_string(line_of(cfg, "alpha:")) + ")");
}

TEST(Config, MoreOutOfRangeValues) {
  const std::string cfg = test::paper("fig6_regulation.yaml");
  auto has = [&](const std::vector<std::string>& o, const std::string& part) {
    const std::string m = config_error(cfg, o);
    EXPECT_NE(m.find(part), std::string::npos) << m;
  };
  has({"sample_time=0"}, "sample_time: expected a number in [1e-07, 10], got '0'");
  has({"plant.inertia=-0.003"}, "plant.inertia: expected a number in [1e-09, 1e+06], got '-0.003'");
  has({"network.state_delay.fraction=1.5"}, "network.state_delay.fraction: expected a number in [0, 1), got '1.5'");
  has({"network.loss.state=1"}, "network.loss.state: expected a number in [0, 1), got '1'");
  has({"mode=fast"}, "mode: expected one of lockstep | realtime, got 'fast'");
  has({"controller.pd.derivative_on=both"}, "controller.pd.derivative_on: expected one of error | measurement");
  has({"controller.alpha=null"}, "controller.nominal_inertia: required key is missing");
  has({"controller.pd.kp=[1, 2]"}, "controller.pd.kp: expected a number in [0, 1e+14] (kp*sample_time^2 <= 1e6), got a list");
  has({"network.command_delay.samples=1.5"}, "network.command_delay.samples: expected an integer in [0, 1000]");
  has({"plant.sensor.velocity_bandwidth=-1"}, "plant.sensor.velocity_bandwidth: expected a number in (0, 1e+10] or null (velocity_bandwidth*sample_time <= 1e6)");
  has({"duration=1e-5"}, "duration: expected at least one sample_time");
  has({"controller=null"}, "--set controller: controller.nominal_inertia: required key is missing");
  // fig6: T_s = 100 µs, so the spin is at most 50 µs
  has({"realtime.spin_us=60"}, "realtime.spin_us: expected a number in [0, 50], got '60'");
  has({"realtime.fifo_threads=some"}, "realtime.fifo_threads: expected one of loop | all, got 'some'");
  has({"realtime.cpu=-2"}, "realtime.cpu: expected an integer in [-1, 1023]");
  EXPECT_EQ(load_scenario(cfg).realtime.spin_us, 20.0);  // min(20 µs, T_s/4)
  EXPECT_EQ(load_scenario(cfg, {"sample_time=4e-5"}).realtime.spin_us, 10.0);
  EXPECT_EQ(config_error("/nonexistent/x.yaml"), "/nonexistent/x.yaml: file not found");
}

// A shipped scenario by its bare name: config/paper/ or config/scenarios/ of the data directory
// (here the source tree), with or without .yaml; an unknown name says where the shipped ones are.
TEST(Config, ShippedScenariosResolveByName) {
  EXPECT_EQ(resolve_scenario_path("fig5"), std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig5.yaml");
  EXPECT_EQ(resolve_scenario_path("latency_spike.yaml"), std::string(DOBLAB_SOURCE_DIR) + "/config/scenarios/latency_spike.yaml");
  EXPECT_EQ(load_scenario("fig6_regulation").name, load_scenario(test::paper("fig6_regulation.yaml")).name);
  EXPECT_EQ(resolve_scenario_path("./fig5"), "./fig5");  // a path stays a path
  const std::string m = config_error("no_such_scenario");
  EXPECT_NE(m.find("no_such_scenario: file not found (nor a shipped scenario of that name"), std::string::npos) << m;
}

// The real binary: exit code 2 and the same message on stderr.
TEST(Config, CliExitsWithCode2AndTheMessage) {
  test::TempDir out;
  for (const BadCase& c : kBad) {
    const std::string path = test::fixture(std::string(c.fixture) + ".yaml");
    const auto r = test::run_command(test::doblab_bin() + " simulate " + path + " --out " + out.str());
    EXPECT_EQ(r.exit_code, 2) << c.fixture << ": " << r.output;
    const std::string want = "doblab simulate: config error: " + path + ":" +
                             std::to_string(line_of(path, c.line_needle)) + ": " + c.expected + "\n";
    EXPECT_EQ(r.output, want) << c.fixture;
  }
  const auto syntax = test::run_command(test::doblab_bin() + " simulate " + test::fixture("syntax_error.yaml"));
  EXPECT_EQ(syntax.exit_code, 2);
  EXPECT_NE(syntax.output.find("YAML syntax error"), std::string::npos) << syntax.output;
  const auto bad_set = test::run_command(test::doblab_bin() + " simulate " + test::paper("fig6_regulation.yaml") +
                                         " --out " + out.str() + " --set foo");
  EXPECT_EQ(bad_set.exit_code, 2);
  EXPECT_EQ(bad_set.output, "doblab simulate: config error: --set foo: expected key.path=value\n");
  const auto range_set = test::run_command(test::doblab_bin() + " simulate " + test::paper("fig6_regulation.yaml") +
                                           " --out " + out.str() + " --set controller.dob.bandwidth=-5");
  EXPECT_EQ(range_set.exit_code, 2);
  EXPECT_NE(range_set.output.find("controller.dob.bandwidth: expected a number in (0, 1e+10] (bandwidth*sample_time <= 1e6), got '-5'"), std::string::npos);
  // A good run exits 0 and writes nothing on stderr about config.
  const auto ok = test::run_command(test::doblab_bin() + " simulate " + test::paper("fig5.yaml") + " --out " +
                                    out.str());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

// ---- strictness: what yaml-cpp would accept silently ----

namespace {

std::string text_error(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  return test::config_error_of([&] { load_scenario_from_string(yaml, "t.yaml", overrides); }, yaml);
}

// The Fig. 6 file with line `from` (a prefix) replaced by `to`.
std::string fig6_with(const std::string& from, const std::string& to) {
  std::string text = test::read_text(test::paper("fig6_regulation.yaml"));
  const auto at = text.find("\n" + from);
  EXPECT_NE(at, std::string::npos) << from;
  const auto end = text.find('\n', at + 1);
  return text.substr(0, at + 1) + to + text.substr(end);
}

int fig6_line(const std::string& prefix) { return line_of(test::paper("fig6_regulation.yaml"), prefix); }

}  // namespace

TEST(ConfigStrict, DuplicateKeyNamesBothLines) {
  const int l = fig6_line("duration:");
  const std::string y = fig6_with("duration:", "duration: 1.0\nduration: abc");
  EXPECT_EQ(text_error(y), "t.yaml:" + std::to_string(l + 1) + ": duration: duplicate key (first given at line " +
                               std::to_string(l) + ")");
  // nested and in flow style
  EXPECT_EQ(text_error(fig6_with("  pd:", "  pd: {kp: 1000.0, kd: 25.0, kp: 5}")),
            "t.yaml:" + std::to_string(fig6_line("  pd:")) + ": controller.pd.kp: duplicate key (first given at line " +
                std::to_string(fig6_line("  pd:")) + ")");
}

TEST(ConfigStrict, SecondDocumentIsRejected) {
  const std::string y = test::read_text(test::paper("fig6_regulation.yaml")) + "---\nname: other\n";
  const int n = static_cast<int>(std::count(y.begin(), y.end(), '\n'));
  EXPECT_EQ(text_error(y), "t.yaml:" + std::to_string(n - 1) +
                               ": a second YAML document ('---') is not supported: one scenario per file");
}

TEST(ConfigStrict, NumbersMustBePlainDecimal) {
  const int l = fig6_line("duration:");
  const std::string at = "t.yaml:" + std::to_string(l) + ": duration: expected a number in (0, 1e+06], got ";
  EXPECT_EQ(text_error(fig6_with("duration:", "duration: '1.0'")),
            at + "the quoted string '1.0' (a number must be written plain, without quotes or tags)");
  EXPECT_EQ(text_error(fig6_with("duration:", "duration: \"1.0\"")),
            at + "the quoted string '1.0' (a number must be written plain, without quotes or tags)");
  EXPECT_EQ(text_error(fig6_with("duration:", "duration: !!str 1.0")),
            at + "'1.0' tagged tag:yaml.org,2002:str (a number must be written plain, without quotes or tags)");
  EXPECT_EQ(text_error(fig6_with("duration:", "duration: 0x14")),
            at + "'0x14' (hexadecimal is not accepted: write numbers in decimal)");
  EXPECT_EQ(text_error(fig6_with("duration:", "duration: 0o17")),
            at + "'0o17' (octal is not accepted: write numbers in decimal)");
  EXPECT_EQ(text_error(fig6_with("duration:", "duration: 017")),
            at + "'017' (a leading zero is not accepted (YAML 1.1 reads 017 as octal): write 17 or 0.17)");
  EXPECT_EQ(text_error(fig6_with("duration:", "duration: .inf")), at + "'.inf'");
  const std::string cfg = test::paper("fig6_regulation.yaml");
  EXPECT_EQ(config_error(cfg, {"network.domain=0x14"}),
            "--set network.domain: network.domain: expected an integer in [0, 232], got '0x14' (hexadecimal is not "
            "accepted: write numbers in decimal)");
  EXPECT_EQ(config_error(cfg, {"network.domain='5'"}),
            "--set network.domain: network.domain: expected an integer in [0, 232], got the quoted string '5' (a "
            "number must be written plain, without quotes or tags)");
  // the accepted forms
  EXPECT_EQ(test::paper_scenario("fig6_regulation.yaml", {"duration=+5e-1"}).duration, 0.5);
  EXPECT_EQ(test::paper_scenario("fig6_regulation.yaml", {"duration=.25"}).duration, 0.25);
  EXPECT_EQ(test::paper_scenario("fig6_regulation.yaml", {"network.domain=+7"}).network.domain, 7);
}

TEST(ConfigStrict, UnterminatedQuoteIsASyntaxErrorAtItsLine) {
  const int l = fig6_line("name:");
  EXPECT_EQ(text_error(fig6_with("name:", "name: 'fig6")),
            "t.yaml:" + std::to_string(l) + ": name: unterminated quoted string (no closing ')");
  EXPECT_EQ(text_error(fig6_with("name:", "name: \"fig6")),
            "t.yaml:" + std::to_string(l) + ": name: unterminated quoted string (no closing \")");
}

TEST(ConfigStrict, UnknownKeysSuggestTheClosestKnownKey) {
  const int l = fig6_line("  dob:");
  EXPECT_EQ(text_error(fig6_with("  dob:", "  dob: {bandwith: 1000.0, variant: paper}")),
            "t.yaml:" + std::to_string(l) +
                ": controller.dob.bandwith: unknown key, did you mean 'bandwidth'? (controller.dob.bandwidth is "
                "required: a number in (0, 1e+10] (bandwidth*sample_time <= 1e6))");
  const int m = fig6_line("mode:");
  EXPECT_EQ(text_error(fig6_with("mode:", "mode: lockstep\nsampletime: 1")),
            "t.yaml:" + std::to_string(m + 1) +
                ": sampletime: unknown key, did you mean 'sample_time'? (expected one of: about, axes, controller, "
                "divergence_bound, duration, expect, faults, mode, name, network, output, plant, realtime, robot, sample_time)");
  // nothing close: no suggestion
  EXPECT_EQ(text_error(fig6_with("mode:", "mode: lockstep\nzzz: 1")),
            "t.yaml:" + std::to_string(m + 1) +
                ": zzz: unknown key (expected one of: about, axes, controller, divergence_bound, duration, expect, faults, mode, name, "
                "network, output, plant, realtime, robot, sample_time)");
}

TEST(ConfigStrict, SetErrorsNameTheSet) {
  const std::string cfg = test::paper("fig6_regulation.yaml");
  EXPECT_EQ(config_error(cfg, {"bogus.deep.key=1"}),
            "--set bogus.deep.key: bogus: unknown key (expected one of: about, axes, controller, divergence_bound, "
            "duration, expect, faults, mode, name, network, output, plant, realtime, robot, sample_time)");
  EXPECT_EQ(config_error(cfg, {"plant.disturbance.fricton.coulomb=1"}),
            "--set plant.disturbance.fricton.coulomb: plant.disturbance.fricton: unknown key, did you mean "
            "'friction'? (expected one of: friction, load_steps, multisine, sine)");
  EXPECT_EQ(config_error(cfg, {"duration=[1, 2"}).rfind("--set duration=[1, 2: YAML syntax error", 0), 0u);
  EXPECT_EQ(config_error(cfg, {"duration=&a [*a]"}),
            "--set duration=&a [*a]: YAML aliases (*name) are not supported: write the value out");
  EXPECT_EQ(config_error(cfg, {"plant.in ertia=1"}),
            "--set plant.in ertia=1: key path component 'in ertia' must be letters, digits and '_' (a list item: key[n])");
  // a scalar or list at the top level cannot take a --set
  EXPECT_EQ(text_error("5\n", {"duration=1"}), "t.yaml:1: expected a YAML mapping at the top level, got '5'");
  EXPECT_EQ(text_error("[1, 2]\n", {"duration=1"}), "t.yaml:1: expected a YAML mapping at the top level, got a list");
}

TEST(ConfigStrict, AliasesDeepNestingAndComplexKeysAreRejected) {
  EXPECT_EQ(text_error("a: &x 1\nb: *x\n"), "t.yaml:2: b: YAML aliases (*name) are not supported: write the value out");
  std::string deep = "a: ";
  for (int i = 0; i < 40; ++i) deep += "[";
  for (int i = 0; i < 40; ++i) deep += "]";
  const std::string m = text_error(deep + "\n");
  EXPECT_EQ(m.rfind("t.yaml:1: a[0]", 0), 0u) << m;
  EXPECT_NE(m.find(": nesting deeper than 32 levels"), std::string::npos) << m;
  EXPECT_EQ(text_error("name: x\n? [a]\n: 1\n"), "t.yaml:2: a mapping or list as a key is not supported");
  EXPECT_EQ(text_error("name: x\n: 1\n"), "t.yaml:2: an empty (null) key is not supported");
}

TEST(ConfigStrict, TextMustBeUtf8WithoutControlCharacters) {
  EXPECT_EQ(text_error("name: x\nmode: \xff\n"), "t.yaml:2: not valid UTF-8 text (byte 14)");
  EXPECT_EQ(text_error(std::string("name: x\nmode: a\0b\n", 18)), "t.yaml:2: control character \\x00 (byte 15)");
  const std::string cfg = test::paper("fig6_regulation.yaml");
  EXPECT_EQ(config_error(cfg, {"name=\"a\\0b\""}),
            "--set name: name: expected a non-empty string, got the quoted string 'a\\x00b' (contains a control "
            "character)");
  EXPECT_EQ(config_error(cfg, {"output.dir=\"a\\udc80\""}),
            "--set output.dir=\"a\\udc80\": YAML syntax error: invalid unicode: 56448");  // a lone surrogate
  EXPECT_EQ(config_error(cfg, {"name=a\xC3"}), "--set name=a\\xC3: the value is not valid UTF-8");
}

TEST(ConfigStrict, NameIsASafeFileName) {
  const std::string cfg = test::paper("fig6_regulation.yaml");
  const std::string want = "--set name: name: expected 1 to 100 characters of [A-Za-z0-9._-], not starting with '.', got ";
  EXPECT_EQ(config_error(cfg, {"name=../../escape"}), want + "'../../escape'");
  EXPECT_EQ(config_error(cfg, {"name=.hidden"}), want + "'.hidden'");
  EXPECT_EQ(config_error(cfg, {"name=a b"}), want + "'a b'");
  EXPECT_EQ(config_error(cfg, {"name=" + std::string(101, 'a')}), want + "'" + std::string(77, 'a') + "...'");
  EXPECT_EQ(config_error(cfg, {"name=caf\xC3\xA9"}), want + "'caf\xC3\xA9'");
  EXPECT_EQ(test::paper_scenario("fig6_regulation.yaml", {"name=Run_1.b-2"}).name, "Run_1.b-2");
  EXPECT_EQ(test::paper_scenario("fig6_regulation.yaml", {"name=" + std::string(100, 'a')}).name.size(), 100u);
}

// Paths that are not regular files are refused before anything opens them.
TEST(ConfigStrict, ConfigPathMustBeARegularFile) {
  test::TempDir dir;
  const std::string fifo = dir.str() + "/fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(config_error(fifo), fifo + ": is a FIFO (named pipe), expected a regular file");
  const std::string a = dir.str() + "/a.yaml", b = dir.str() + "/b.yaml";
  ASSERT_EQ(::symlink(a.c_str(), b.c_str()), 0);
  ASSERT_EQ(::symlink(b.c_str(), a.c_str()), 0);
  EXPECT_EQ(config_error(a), a + ": too many levels of symbolic links (a symlink loop?)");
  EXPECT_EQ(config_error(dir.str()), dir.str() + ": is a directory, expected a regular file");
  EXPECT_EQ(config_error("/dev/null"), "/dev/null: is a device, expected a regular file");
  const std::string longp = "/tmp/" + std::string(5000, 'x');
  const std::string m = config_error(longp);
  EXPECT_EQ(m.rfind("/tmp/xxx", 0), 0u) << m;
  EXPECT_NE(m.find("...xxx"), std::string::npos) << m;  // shortened for the message
  EXPECT_EQ(m.substr(m.size() - 15), ": path too long");
  EXPECT_LT(m.size(), 300u);
  // a profile given as a FIFO
  const std::string cfg = test::paper("fig6_regulation.yaml");
  EXPECT_EQ(config_error(cfg, {"network.profile=" + fifo}),
            "--set network.profile: network.profile: expected 'loopback' or the path of a Fast DDS XML profile "
            "file, got '" + fifo + "' (is a FIFO (named pipe), expected a regular file)");
  // the CLI: exit 2, and no hang on the FIFO
  const auto r = test::run_command("timeout 20 " + test::doblab_bin() + " simulate " + fifo);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "doblab simulate: config error: " + fifo + ": is a FIFO (named pipe), expected a regular file\n");
}

// ---- ranges: no accepted value can hang the integrator or blow up the loop ----

TEST(ConfigRanges, FrictionStiffnessIsBoundedRelativeToTheSampleTime) {
  const std::string cfg = test::paper("fig6_regulation.yaml");
  // F_c·T_s/(J_m·v_s) ≤ 10  =>  v_s ≥ 0.05·1e-4/(10·0.003) = 1.6667e-4 rad/s
  const std::string want =
      "--set plant.disturbance.friction.coulomb_velocity: plant.disturbance.friction.coulomb_velocity: expected a "
      "number in [0.000166667, 1e+06] (coulomb*sample_time/(inertia*coulomb_velocity) <= 10 bounds the RK4 "
      "sub-steps per sample), got ";
  EXPECT_EQ(config_error(cfg, {"plant.disturbance.friction.coulomb_velocity=1e-7"}), want + "'1e-7'");
  EXPECT_EQ(config_error(cfg, {"plant.disturbance.friction.coulomb_velocity=1e-308"}), want + "'1e-308'");
  EXPECT_EQ(config_error(cfg, {"plant.disturbance.friction.coulomb_velocity=1.6e-4"}), want + "'1.6e-4'");
  const Scenario edge = test::paper_scenario("fig6_regulation.yaml", {"plant.disturbance.friction.coulomb_velocity=1.67e-4"});
  EXPECT_LE(edge.plant.disturbance.friction.coulomb * edge.sample_time /
                (edge.plant.inertia * edge.plant.disturbance.friction.coulomb_velocity),
            10.0);
  // without Coulomb friction v_s only has its absolute bounds
  EXPECT_NO_THROW(test::paper_scenario("fig6_regulation.yaml", {"plant.disturbance.friction.coulomb=0",
                                                                "plant.disturbance.friction.coulomb_velocity=1e-9"}));
  EXPECT_EQ(config_error(cfg, {"plant.disturbance.friction.coulomb=9223372036854775808"}),
            "--set plant.disturbance.friction.coulomb: plant.disturbance.friction.coulomb: expected a number in [0, "
            "1e+06], got '9223372036854775808'");
  EXPECT_EQ(config_error(cfg, {"plant.disturbance.friction.viscous=1e5"}),
            "--set plant.disturbance.friction.viscous: plant.disturbance.friction.viscous: expected a number in [0, "
            "480] (viscous*sample_time/(inertia*substeps) <= 2 keeps the RK4 sub-step stable), got '1e5'");
  EXPECT_EQ(config_error(cfg, {"plant.substeps=33"}),
            "--set plant.substeps: plant.substeps: expected an integer in [1, 32], got '33'");
}

TEST(ConfigRanges, GainsBandwidthsDelaysAndAlpha) {
  const std::string cfg = test::paper("fig6_regulation.yaml");
  EXPECT_EQ(config_error(cfg, {"controller.dob.bandwidth=1e308"}),
            "--set controller.dob.bandwidth: controller.dob.bandwidth: expected a number in (0, 1e+10] "
            "(bandwidth*sample_time <= 1e6), got '1e308'");
  EXPECT_EQ(config_error(cfg, {"controller.pd.kd=1e11"}),
            "--set controller.pd.kd: controller.pd.kd: expected a number in [0, 1e+10] (kd*sample_time <= 1e6), got "
            "'1e11'");
  EXPECT_EQ(config_error(cfg, {"network.state_delay.samples=1001"}),
            "--set network.state_delay.samples: network.state_delay.samples: expected an integer in [0, 1000], got "
            "'1001'");
  EXPECT_EQ(test::paper_scenario("fig6_regulation.yaml", {"network.state_delay.samples=1000"}).network.state_delay.samples,
            1000);
  EXPECT_EQ(config_error(cfg, {"controller.alpha=2e6"}),
            "--set controller.alpha: controller.alpha: expected a number in [1e-06, 1e+06], got '2e6'");
  // nominal_inertia instead of alpha: its range is the α range times J_m·K_τn/K_τ = 0.003
  EXPECT_EQ(config_error(cfg, {"controller.alpha=null", "controller.nominal_inertia=1e4"}),
            "--set controller.nominal_inertia: controller.nominal_inertia: expected a number in [3e-09, 3000] (alpha "
            "= nominal_inertia*torque_constant/(inertia*nominal_torque_constant) in [1e-06, 1e+06]), got '1e4'");
  EXPECT_EQ(config_error(cfg, {"plant.sensor.velocity_filter=analog", "plant.sensor.velocity_bandwidth=2e5"}),
            "--set plant.sensor.velocity_bandwidth: plant.sensor.velocity_bandwidth: expected a number in (0, 160000] "
            "or null (velocity_bandwidth*sample_time/substeps <= 2 keeps the RK4 sub-step stable), got '2e5'");
  EXPECT_EQ(config_error(cfg, {"duration=20000"}),
            "--set duration: duration: expected at most 1e8 samples (duration/sample_time), got 200000000");
  EXPECT_EQ(config_error(cfg, {"divergence_bound=1e13"}),
            "--set divergence_bound: divergence_bound: expected a number in (0, 1e+12], got '1e13'");
  const std::string many = [] {
    std::string l = "plant.disturbance.load_steps=[";
    for (int i = 0; i < 1001; ++i) l += std::string(i ? "," : "") + "{time: 0.1, torque: 0.1}";
    return l + "]";
  }();
  EXPECT_EQ(config_error(cfg, {many}),
            "--set plant.disturbance.load_steps: plant.disturbance.load_steps: expected a list of at most 1000 {time, "
            "torque}, got a list");
}

// `doblab scenarios --json` lists every shipped file by the name it runs by, each loading.
TEST(Config, ScenariosListsEveryShippedFile) {
  const auto r = test::run_command(test::doblab_bin() + " scenarios --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto list = nlohmann::json::parse(r.output);
  std::size_t files = 0;
  for (const char* dir : {"/config/paper", "/config/scenarios"}) {
    for (const auto& e : std::filesystem::directory_iterator(std::string(DOBLAB_SOURCE_DIR) + dir)) files += e.path().extension() == ".yaml";
  }
  EXPECT_EQ(list.size(), files);
  for (const auto& s : list) {
    EXPECT_FALSE(s.contains("error")) << s.dump();
    EXPECT_FALSE(s["about"].get<std::string>().empty()) << s["name"];
    EXPECT_EQ(resolve_scenario_path(s["name"].get<std::string>()), s["file"].get<std::string>());
  }
}
