#!/usr/bin/env python3
"""Writes tests/unit/configs/malformed/: one small bad scenario per file and expected.tsv
(file, exit class, the message fragment the loader must produce: "FILE:LINE: key.path: ...").

Run from the repository root: python3 scripts/gen-malformed-configs.py
The files are committed; tests/unit/scenario/test_malformed_configs.cpp loads every one.
"""
import os
import shutil

OUT = os.path.join("tests", "unit", "configs", "malformed")

# The Fig. 6 regulation scenario in block style, one scalar per line: (indent, key, value).
BASE = [
    (0, "name", "fig6-regulation"),
    (0, "mode", "lockstep"),
    (0, "duration", "1.0"),
    (0, "sample_time", "1.0e-4"),
    (0, "plant", None),
    (1, "inertia", "0.003"),
    (1, "torque_constant", "0.25"),
    (1, "current_limit", "null"),
    (1, "initial", None),
    (2, "position", "0.0"),
    (2, "velocity", "0.0"),
    (1, "disturbance", None),
    (2, "load_steps", "[{time: 0.5, torque: 0.2}]"),
    (2, "sine", None),
    (3, "amplitude", "0.0"),
    (3, "frequency", "0.0"),
    (2, "friction", None),
    (3, "coulomb", "0.05"),
    (3, "coulomb_velocity", "0.01"),
    (3, "viscous", "0.002"),
    (1, "sensor", None),
    (2, "velocity_bandwidth", "null"),
    (2, "velocity_noise_std", "0.0"),
    (2, "encoder_counts", "null"),
    (2, "seed", "1"),
    (1, "watchdog_samples", "20"),
    (0, "controller", None),
    (1, "alpha", "1.0"),
    (1, "nominal_torque_constant", "0.25"),
    (1, "dob", None),
    (2, "bandwidth", "1000.0"),
    (2, "variant", "paper"),
    (1, "pd", None),
    (2, "kp", "1000.0"),
    (2, "kd", "25.0"),
    (2, "derivative_on", "error"),
    (1, "reference", None),
    (2, "type", "step"),
    (2, "amplitude", "1.0"),
    (2, "time", "0.0"),
    (0, "network", None),
    (1, "domain", "0"),
    (1, "profile", "loopback"),
    (1, "state_delay", None),
    (2, "samples", "0"),
    (2, "fraction", "0.0"),
    (1, "command_delay", None),
    (2, "samples", "0"),
    (2, "fraction", "0.0"),
    (1, "loss", None),
    (2, "state", "0.0"),
    (2, "command", "0.0"),
    (2, "model", "bernoulli"),
    (0, "realtime", None),
    (1, "fifo", "true"),
    (0, "output", None),
    (1, "dir", "runs"),
]


def paths():
    """Key path of each BASE entry."""
    stack, out = [], []
    for indent, key, _ in BASE:
        stack = stack[:indent] + [key]
        out.append(".".join(stack))
    return out


PATHS = paths()
HEADER_LINES = 1  # "# malformed: ..." comment


class Case:
    def __init__(self, name, about):
        self.name, self.about = name, about
        self.lines = [(i, k, v) for (i, k, v) in BASE]
        self.extra_text = ""  # appended verbatim
        self.raw = None        # whole file bytes instead of BASE

    def idx(self, path):
        return PATHS.index(path)

    def line(self, path):
        return HEADER_LINES + 1 + self.idx(path)

    def set(self, path, value):
        i, k, _ = self.lines[self.idx(path)]
        self.lines[self.idx(path)] = (i, k, value)
        return self

    def rename(self, path, new_key):
        i, _, v = self.lines[self.idx(path)]
        self.lines[self.idx(path)] = (i, new_key, v)
        return self

    def text(self):
        if self.raw is not None:
            return self.raw
        body = "".join(
            "  " * i + k + (":" if v is None else ": " + v) + "\n" for (i, k, v) in self.lines if k is not None)
        return ("# malformed: " + self.about + "\n" + body + self.extra_text).encode("utf-8", "surrogateescape")


cases = []  # (Case, fragment without the file name)


def add(case, fragment):
    cases.append((case, fragment))


def exp(path):
    return EXPECTED[path]


EXPECTED = {
    "duration": "a number in (0, 1e+06]",
    "sample_time": "a number in [1e-07, 10]",
    "plant.inertia": "a number in [1e-09, 1e+06]",
    "plant.torque_constant": "a number in [1e-09, 1e+06]",
    "plant.initial.position": "a number in [-1e+09, 1e+09]",
    "plant.initial.velocity": "a number in [-1e+09, 1e+09]",
    "plant.disturbance.sine.amplitude": "a number in [-1e+09, 1e+09]",
    "plant.disturbance.sine.frequency": "a number in [0, 1e+07]",
    "plant.disturbance.friction.coulomb": "a number in [0, 1e+06]",
    "plant.disturbance.friction.coulomb_velocity":
        "a number in [0.000166667, 1e+06] (coulomb*sample_time/(inertia*coulomb_velocity) <= 10 bounds the RK4 "
        "sub-steps per sample)",
    "plant.disturbance.friction.viscous":
        "a number in [0, 480] (viscous*sample_time/(inertia*substeps) <= 2 keeps the RK4 sub-step stable)",
    "plant.sensor.velocity_noise_std": "a number in [0, 1e+09]",
    "plant.sensor.seed": "an integer in [0, 9223372036854775807]",
    "plant.watchdog_samples": "an integer in [1, 1000000]",
    "controller.alpha": "a number in [1e-06, 1e+06]",
    "controller.nominal_torque_constant": "a number in [1e-09, 1e+06]",
    "controller.dob.bandwidth": "a number in (0, 1e+10] (bandwidth*sample_time <= 1e6)",
    "controller.pd.kp": "a number in [0, 1e+14] (kp*sample_time^2 <= 1e6)",
    "controller.pd.kd": "a number in [0, 1e+10] (kd*sample_time <= 1e6)",
    "controller.reference.amplitude": "a number in [-1e+09, 1e+09]",
    "controller.reference.time": "a number in [0, 1e+06]",
    "network.domain": "an integer in [0, 232]",
    "network.state_delay.samples": "an integer in [0, 1000]",
    "network.state_delay.fraction": "a number in [0, 1)",
    "network.command_delay.samples": "an integer in [0, 1000]",
    "network.command_delay.fraction": "a number in [0, 1)",
    "network.loss.state": "a number in [0, 1)",
    "network.loss.command": "a number in [0, 1)",
}
# an out-of-range value for each
TOO_BIG = {
    "duration": "2e6", "sample_time": "11", "plant.inertia": "0", "plant.torque_constant": "-0.25",
    "plant.initial.position": "2e9", "plant.initial.velocity": "-2e9",
    "plant.disturbance.sine.amplitude": "1e10", "plant.disturbance.sine.frequency": "-1",
    "plant.disturbance.friction.coulomb": "2e6", "plant.disturbance.friction.coulomb_velocity": "1e-7",
    "plant.disturbance.friction.viscous": "500", "plant.sensor.velocity_noise_std": "-0.1",
    "plant.sensor.seed": "-1", "plant.watchdog_samples": "0", "controller.alpha": "1e-7",
    "controller.nominal_torque_constant": "0", "controller.dob.bandwidth": "1e308",
    "controller.pd.kp": "1e15", "controller.pd.kd": "-1", "controller.reference.amplitude": "1e300",
    "controller.reference.time": "-0.5", "network.domain": "233", "network.state_delay.samples": "1001",
    "network.state_delay.fraction": "1.0", "network.command_delay.samples": "10000",
    "network.command_delay.fraction": "-0.1", "network.loss.state": "1", "network.loss.command": "2",
}
PLAIN = "a number must be written plain, without quotes or tags"
INTEGERS = {"plant.sensor.seed", "plant.watchdog_samples", "network.domain", "network.state_delay.samples",
            "network.command_delay.samples"}

# ---- every numeric key: quoted, a word, hexadecimal, out of range ----
for path in EXPECTED:
    short = path.replace(".", "_")
    value = dict(zip(PATHS, [v for (_, _, v) in BASE]))[path]
    c = Case("num_quoted_" + short, path + " quoted")
    c.set(path, "'" + value + "'")
    add(c, f"{c.line(path)}: {path}: expected {exp(path)}, got the quoted string '{value}' ({PLAIN})")
    c = Case("num_word_" + short, path + " a word")
    c.set(path, "fast")
    add(c, f"{c.line(path)}: {path}: expected {exp(path)}, got 'fast'")
    c = Case("num_hex_" + short, path + " hexadecimal")
    c.set(path, "0x10")
    add(c, f"{c.line(path)}: {path}: expected {exp(path)}, got '0x10' (hexadecimal is not accepted: write numbers in decimal)")
    c = Case("num_range_" + short, path + " out of range")
    c.set(path, TOO_BIG[path])
    add(c, f"{c.line(path)}: {path}: expected {exp(path)}, got '{TOO_BIG[path]}'")

for path in sorted(INTEGERS):
    short = path.replace(".", "_")
    c = Case("int_point_" + short, path + " with a decimal point")
    c.set(path, "1.5")
    add(c, f"{c.line(path)}: {path}: expected {exp(path)}, got '1.5'")

# ---- other number spellings ----
for tag, val, note in [("tagged_str", "!!str 1.0", "'1.0' tagged tag:yaml.org,2002:str (" + PLAIN + ")"),
                       ("tagged_float", "!!float 1.0", "'1.0' tagged tag:yaml.org,2002:float (" + PLAIN + ")"),
                       ("double_quoted", '"1.0"', "the quoted string '1.0' (" + PLAIN + ")"),
                       ("octal", "0o17", "'0o17' (octal is not accepted: write numbers in decimal)"),
                       ("leading_zero", "01", "'01' (a leading zero is not accepted (YAML 1.1 reads 017 as octal): write 17 or 0.17)"),
                       ("underscore", "1_0", "'1_0' (digit separators '_' are not accepted)"),
                       ("inf", ".inf", "'.inf'"), ("nan", ".nan", "'.nan'"),
                       ("huge", "1e400", "'1e400' (beyond the range of a double)"),
                       ("list", "[1.0]", "a list"), ("map", "{value: 1.0}", "a mapping"),
                       ("null_required", "null", "null"), ("with_unit", "1.0s", "'1.0s'")]:
    c = Case("spelling_" + tag, "duration written as " + val)
    c.set("duration", val)
    add(c, f"{c.line('duration')}: duration: expected {exp('duration')}, got {note}")

# ---- duplicate keys ----
for path in ["duration", "plant.inertia", "controller.dob.bandwidth", "network.command_delay.fraction", "name"]:
    c = Case("dup_" + path.replace(".", "_"), "duplicate " + path)
    i = c.idx(path)
    ind, key, val = c.lines[i]
    c.lines.insert(i + 1, (ind, key, val if path != "duration" else "abc"))
    add(c, f"{c.line(path) + 1}: {path}: duplicate key (first given at line {c.line(path)})")
c = Case("dup_flow", "duplicate key in a flow mapping")
c.set("plant.initial.position", "0.0")
c.lines[c.idx("plant.initial")] = (1, "initial", "{position: 0.0, velocity: 0.0, position: 1.0}")
c.lines[c.idx("plant.initial.position")] = (0, None, None)
c.lines[c.idx("plant.initial.velocity")] = (0, None, None)
add(c, f"{c.line('plant.initial')}: plant.initial.position: duplicate key (first given at line {c.line('plant.initial')})")

# ---- structure ----
c = Case("second_document", "a second YAML document")
c.extra_text = "---\nname: other\n"
add(c, f"{HEADER_LINES + len(BASE) + 1}: a second YAML document ('---') is not supported: one scenario per file")
c = Case("alias", "an alias")
c.set("duration", "&d 1.0").set("sample_time", "*d")
add(c, f"{c.line('sample_time')}: sample_time: YAML aliases (*name) are not supported: write the value out")
c = Case("merge_key", "a merge key through an alias")
c.set("controller.dob.bandwidth", "&g 1000.0").set("controller.pd.kp", "*g")
add(c, f"{c.line('controller.pd.kp')}: controller.pd.kp: YAML aliases (*name) are not supported")
c = Case("unterminated_single", "an unterminated single quote")
c.set("name", "'fig6")
add(c, f"{c.line('name')}: name: unterminated quoted string (no closing ')")
c = Case("unterminated_double", "an unterminated double quote")
c.set("output.dir", '"runs')
add(c, f"{c.line('output.dir')}: output.dir: unterminated quoted string (no closing \")")
c = Case("unterminated_flow", "an unclosed flow sequence")
c.set("plant.disturbance.load_steps", "[{time: 0.5, torque: 0.2}")
add(c, f"{c.line('plant.disturbance.load_steps') + 1}: YAML syntax error: end of sequence flow not found")
c = Case("deep_nesting", "nesting 40 levels deep")
c.set("plant.current_limit", "[" * 40 + "]" * 40)
add(c, f"{c.line('plant.current_limit')}: plant.current_limit[0]")
c = Case("complex_key", "a list as a key")
c.extra_text = "? [a, b]\n: 1\n"
add(c, f"{HEADER_LINES + len(BASE) + 1}: a mapping or list as a key is not supported")
c = Case("empty_key", "an empty key")
c.extra_text = ": 1\n"
add(c, f"{HEADER_LINES + len(BASE) + 1}: an empty (null) key is not supported")
c = Case("scalar_root", "a scalar document")
c.raw = b"5\n"
add(c, ":1: expected a YAML mapping at the top level, got '5'")
c = Case("list_root", "a list document")
c.raw = b"- name: x\n- duration: 1\n"
add(c, ":1: expected a YAML mapping at the top level, got a list")
c = Case("empty_file", "an empty file")
c.raw = b""
add(c, ": expected a YAML mapping at the top level")
c = Case("comment_only", "only a comment")
c.raw = b"# nothing here\n"
add(c, ": expected a YAML mapping at the top level")
c = Case("tab_indent", "a tab in the indentation")
c.raw = Case("x", "a tab in the indentation").text().replace(b"\n  inertia:", b"\n\tinertia:")
add(c, f"{c.line('plant.inertia')}: YAML syntax error: illegal map value")

# ---- bytes ----
c = Case("nul_byte", "a NUL byte")
c.raw = Case("x", "a NUL byte").text().replace(b"mode: lockstep", b"mode: lock\x00step")
add(c, f"{HEADER_LINES + 2}: control character \\x00")
c = Case("non_utf8", "a byte that is not UTF-8")
c.raw = Case("x", "a byte that is not UTF-8").text().replace(b"fig6-regulation", b"fig6-\xff")
add(c, f"{HEADER_LINES + 1}: not valid UTF-8 text")
c = Case("overlong_utf8", "an overlong UTF-8 sequence")
c.raw = Case("x", "an overlong UTF-8 sequence").text().replace(b"runs", b"r\xc0\xafns")
add(c, f"{c.line('output.dir')}: not valid UTF-8 text")
c = Case("bell_char", "a control character")
c.raw = Case("x", "a control character").text().replace(b"runs", b"ru\x07ns")
add(c, f"{c.line('output.dir')}: control character \\x07")
c = Case("escaped_nul", "a NUL through a double-quoted escape")
c.set("output.dir", '"ru\\0ns"')
add(c, f"{c.line('output.dir')}: output.dir: expected a non-empty string, got the quoted string 'ru\\x00ns' (contains a control character)")
c = Case("string_too_long", "a 5000-byte output.dir")
c.set("output.dir", "d" * 5000)
add(c, f"{c.line('output.dir')}: output.dir: expected a string of at most 4096 bytes")

# ---- name ----
NAME = "name: expected 1 to 100 characters of [A-Za-z0-9._-], not starting with '.', got "
for tag, val, shown in [("dotdot", "../../escape", "'../../escape'"), ("hidden", ".hidden", "'.hidden'"),
                        ("space", "'a b'", "the quoted string 'a b'"), ("slash", "runs/x", "'runs/x'"),
                        ("long", "n" * 101, "'" + "n" * 77 + "...'"), ("unicode", "café", "'café'"),
                        ("dollar", "'$(touch x)'", "the quoted string '$(touch x)'")]:
    c = Case("name_" + tag, "name " + tag)
    c.set("name", val)
    add(c, f"{c.line('name')}: {NAME}{shown}")

# ---- choices ----
for path, val, options in [("mode", "fast", "lockstep | realtime"),
                           ("controller.dob.variant", "papr", "paper | time_aligned | off"),
                           ("controller.pd.derivative_on", "both", "error | measurement"),
                           ("controller.reference.type", "ramp", "step | smooth_step | sine | chirp"),
                           ("network.loss.model", "bursty", "bernoulli | gilbert_elliott")]:
    c = Case("choice_" + path.replace(".", "_"), path + " not an option")
    c.set(path, val)
    add(c, f"{c.line(path)}: {path}: expected one of {options}, got '{val}'")
c = Case("bool_word", "realtime.fifo: yes")
c.set("realtime.fifo", "yes")
add(c, f"{c.line('realtime.fifo')}: realtime.fifo: expected true or false, got 'yes'")
c = Case("bool_quoted", "realtime.fifo quoted")
c.set("realtime.fifo", "'true'")
add(c, f"{c.line('realtime.fifo')}: realtime.fifo: expected true or false, got the quoted string 'true' (write it plain, without quotes or tags)")

# ---- unknown and missing keys ----
c = Case("typo_required", "inertia misspelt")
c.rename("plant.inertia", "inertai")
add(c, f"{c.line('plant.inertia')}: plant.inertai: unknown key, did you mean 'inertia'? (plant.inertia is required: a number in [1e-09, 1e+06])")
c = Case("typo_bandwidth", "bandwidth misspelt")
c.rename("controller.dob.bandwidth", "bandwith")
add(c, f"{c.line('controller.dob.bandwidth')}: controller.dob.bandwith: unknown key, did you mean 'bandwidth'?")
c = Case("typo_top", "sample_time misspelt")
c.rename("sample_time", "sampletime")
add(c, f"{c.line('sample_time')}: sampletime: unknown key, did you mean 'sample_time'?")
c = Case("typo_section", "friction misspelt")
c.rename("plant.disturbance.friction", "frictoin")
add(c, f"{c.line('plant.disturbance.friction')}: plant.disturbance.frictoin: unknown key, did you mean 'friction'? (expected one of: friction, load_steps, multisine, sine)")
c = Case("typo_optional", "velocity_bandwidth misspelt")
c.rename("plant.sensor.velocity_bandwidth", "velocity_bandwith")
add(c, f"{c.line('plant.sensor.velocity_bandwidth')}: plant.sensor.velocity_bandwith: unknown key, did you mean 'velocity_bandwidth'?")
c = Case("unknown_far", "a key like nothing known")
c.extra_text = "zzz: 1\n"
add(c, f"{HEADER_LINES + len(BASE) + 1}: zzz: unknown key (expected one of: about, controller, divergence_bound, duration, expect, faults, mode, name, network, output, plant, realtime, sample_time)")
c = Case("unknown_nested", "an unknown key in network.loss")
c.lines.insert(c.idx("network.loss.model") + 1, (2, "rate", "0.1"))
add(c, f"{c.line('network.loss.model') + 1}: network.loss.rate: unknown key")
# a missing key is reported at the line of the mapping that lacks it (its first key)
for path, at in [("duration", "name"), ("sample_time", "name"), ("plant.torque_constant", "plant.inertia"),
                 ("controller.nominal_torque_constant", "controller.alpha")]:
    c = Case("missing_" + path.replace(".", "_"), path + " missing")
    c.lines[c.idx(path)] = (0, None, None)
    add(c, f"{c.line(at)}: {path}: required key is missing (expected {exp(path)})")
c = Case("missing_plant", "no plant section")
for p in [p for p in PATHS if p == "plant" or p.startswith("plant.")]:
    c.lines[c.idx(p)] = (0, None, None)
add(c, f":{HEADER_LINES + 1}: plant: required key is missing (expected the plant section)")
c = Case("alpha_and_nominal", "alpha and nominal_inertia both")
c.lines.insert(c.idx("controller.alpha") + 1, (1, "nominal_inertia", "0.003"))
add(c, f"{c.line('controller.alpha')}: controller.alpha: expected exactly one of nominal_inertia and alpha (both given), got '1.0'")
c = Case("neither_alpha", "neither alpha nor nominal_inertia")
c.lines[c.idx("controller.alpha")] = (0, None, None)
add(c, f"{c.line('controller.alpha')}: controller.nominal_inertia: required key is missing (expected nominal_inertia > 0 or alpha > 0)")

# ---- shapes ----
c = Case("plant_scalar", "plant is a number")
c.lines = [l for l, p in zip(c.lines, PATHS) if not p.startswith("plant.")]
c.lines[PATHS.index("plant")] = (0, "plant", "5")
add(c, f"{HEADER_LINES + 5}: plant: expected a mapping, got '5'")
c = Case("load_steps_scalar", "load_steps is a number")
c.set("plant.disturbance.load_steps", "5")
add(c, f"{c.line('plant.disturbance.load_steps')}: plant.disturbance.load_steps: expected a list of {{time, torque}}, got '5'")
c = Case("load_steps_item", "a load step that is a number")
c.set("plant.disturbance.load_steps", "[5]")
add(c, f"{c.line('plant.disturbance.load_steps')}: plant.disturbance.load_steps[0]: expected {{time, torque}}, got '5'")
c = Case("load_steps_time", "a load step at a negative time")
c.set("plant.disturbance.load_steps", "[{time: -1, torque: 0.2}]")
add(c, f"{c.line('plant.disturbance.load_steps')}: plant.disturbance.load_steps[0].time: expected a number in [0, 1e+06], got '-1'")
c = Case("load_steps_many", "1001 load steps")
c.set("plant.disturbance.load_steps", "[" + ", ".join(["{time: 0.1, torque: 0.1}"] * 1001) + "]")
add(c, f"{c.line('plant.disturbance.load_steps')}: plant.disturbance.load_steps: expected a list of at most 1000 {{time, torque}}, got a list")
c = Case("pd_list", "pd is a list")
c.lines = [l for l, p in zip(c.lines, PATHS) if not p.startswith("controller.pd.")]
c.lines[PATHS.index("controller.pd")] = (1, "pd", "[1, 2]")
add(c, f"{HEADER_LINES + PATHS.index('controller.pd') + 1}: controller.pd: expected a mapping, got a list")

# ---- cross-key bounds ----
c = Case("too_many_samples", "duration/sample_time above 1e8")
c.set("duration", "20000")
add(c, f"{c.line('duration')}: duration: expected at most 1e8 samples (duration/sample_time), got 200000000")
c = Case("less_than_a_sample", "duration shorter than one sample")
c.set("duration", "1e-5")
add(c, f"{c.line('duration')}: duration: expected at least one sample_time, got 1e-05")
c = Case("analog_filter_fast", "analog velocity filter too fast for the RK4 sub-step")
c.set("plant.sensor.velocity_bandwidth", "2e5")
c.lines.insert(c.idx("plant.sensor.velocity_bandwidth") + 1, (2, "velocity_filter", "analog"))
add(c, f"{c.line('plant.sensor.velocity_bandwidth')}: plant.sensor.velocity_bandwidth: expected a number in (0, 160000] or null (velocity_bandwidth*sample_time/substeps <= 2 keeps the RK4 sub-step stable), got '2e5'")
c = Case("substeps_many", "33 substeps")
c.lines.insert(c.idx("plant.watchdog_samples") + 1, (1, "substeps", "33"))
add(c, f"{c.line('plant.watchdog_samples') + 1}: plant.substeps: expected an integer in [1, 32], got '33'")
c = Case("profile_missing", "a profile that does not exist")
c.set("network.profile", "/nonexistent/profile.xml")
add(c, f"{c.line('network.profile')}: network.profile: expected 'loopback' or the path of a Fast DDS XML profile file, got '/nonexistent/profile.xml' (file not found)")
c = Case("profile_device", "a profile that is a device")
c.set("network.profile", "/dev/null")
add(c, f"{c.line('network.profile')}: network.profile: expected 'loopback' or the path of a Fast DDS XML profile file, got '/dev/null' (is a device, expected a regular file)")
c = Case("jitter_scale", "jitter beyond 1000 samples")
c.lines.insert(c.idx("network.state_delay.fraction") + 1, (2, "jitter", "{distribution: uniform, scale: 5000}"))
add(c, f"{c.line('network.state_delay.fraction') + 1}: network.state_delay.jitter.scale: expected a number in [0, 1000], got '5000'")

c = Case("name_tagged", "a tagged string: !!binary is not read as meant")
c.set("name", "!!binary ZmlnNg==")
add(c, f"{c.line('name')}: name: expected a non-empty string, got 'ZmlnNg==' tagged tag:yaml.org,2002:binary (a YAML tag is not accepted)")
c = Case("name_c1_control", "a C1 control character (CSI, U+009B) written as a YAML escape")
c.set("name", '"fig6\\u009b31m"')
add(c, f"{c.line('name')}: name: expected a non-empty string, got the quoted string 'fig6\\u009B31m' (contains a control character)")
c = Case("cr_only_lines", "old Mac line endings (CR without LF)")
c.raw = "# malformed: old Mac line endings\rname: fig6\rduration: 1.0\r".encode()
add(c, "1: a carriage return without a line feed (old Mac line endings): write LF or CRLF line endings")


def main():
    if os.path.isdir(OUT):
        shutil.rmtree(OUT)
    os.makedirs(OUT)
    names = set()
    rows = []
    for n, (case, fragment) in enumerate(cases, 1):
        fname = f"m{n:03d}_{case.name}.yaml"
        assert case.name not in names, case.name
        names.add(case.name)
        with open(os.path.join(OUT, fname), "wb") as f:
            f.write(case.text())
        assert "\t" not in fragment and "\n" not in fragment
        if fragment[0].isdigit():
            fragment = ":" + fragment  # FILE:LINE: ...
        rows.append(f"{fname}\t2\t{fname}{fragment}\n")
    with open(os.path.join(OUT, "expected.tsv"), "w", encoding="utf-8") as f:
        f.write("# file\texit class\tmessage fragment (generated by scripts/gen-malformed-configs.py)\n")
        f.writelines(rows)
    print(f"wrote {len(rows)} malformed configs to {OUT}")


if __name__ == "__main__":
    main()
