#include "core/config.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "../input_error.h"

using namespace dcuprl;

using dcuprl::testing::input_error_of;

TEST(Config, ReadsValuesAndRecordsDefaults) {
  Config c = Config::from_text("collect:\n  length: 50\n  speed_scale: 2.5\n", "quick.yaml");
  EXPECT_EQ(c.get<int>("collect.length", 7), 50);
  EXPECT_DOUBLE_EQ(c.get<double>("collect.speed_scale", 1.0), 2.5);
  EXPECT_EQ(c.get<int>("collect.block_sequences", 16), 16);
  c.check_all_keys_known();
  EXPECT_NE(c.resolved_yaml().find("block_sequences: 16"), std::string::npos);
}

TEST(Config, UnknownKeyNamesKeyPathAndFile) {
  Config c = Config::from_text("collect:\n  length: 50\n  lenght: 60\n", "profiles/quick.yaml");
  c.get<int>("collect.length", 1);
  const std::string msg = input_error_of([&] { c.check_all_keys_known(); });
  EXPECT_NE(msg.find("profiles/quick.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("collect.lenght"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
}

TEST(Config, MistypedValueNamesKeyAndFoundValue) {
  Config c = Config::from_text("collect:\n  length: fifty\n", "q.yaml");
  const std::string msg = input_error_of([&] { c.get<int>("collect.length", 1); });
  EXPECT_NE(msg.find("q.yaml: collect.length"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'fifty'"), std::string::npos) << msg;
  Config d = Config::from_text("collect:\n  length: 2.5\n", "q.yaml");
  EXPECT_THROW(d.get<int>("collect.length", 1), InputError);
}

TEST(Config, ListsOfMapsAreCheckedElementByElement) {
  Config c = Config::from_text("meshes:\n  - {file: a.obj}\n  - {file: b.obj, textur: t.png}\n", "w.yaml");
  ASSERT_EQ(c.list_size("meshes"), 2u);
  c.get<std::string>("meshes[0].file", "");
  c.get<std::string>("meshes[1].file", "");
  c.get<std::string>("meshes[1].texture", "");
  const std::string msg = input_error_of([&] { c.check_all_keys_known(); });
  EXPECT_NE(msg.find("meshes[1].textur"), std::string::npos) << msg;
}

TEST(Config, OverridesReplaceFileValues) {
  Config c = Config::from_text("collect:\n  length: 50\n", "q.yaml");
  c.set_override("collect.length=200");
  c.set_override("collect.new_key=3");
  EXPECT_EQ(c.get<int>("collect.length", 1), 200);
  EXPECT_EQ(c.get<int>("collect.new_key", 1), 3);
  EXPECT_THROW(c.set_override("no_equals_sign"), InputError);
}

// A bad value given with --set is blamed on the flag, one from the file on the file.
TEST(Config, ErrorsNameWhereTheValueCameFrom) {
  Config c = Config::from_text("rl:\n  batch_size: 64\n  steps: x\n", "q.yaml");
  c.set_override("rl.batch_size=-3");
  c.set_override("rl.reward={kind: speed, step: y}");
  std::string msg = input_error_of([&] { c.get_in_range<int>("rl.batch_size", 1, 1, 100); });
  EXPECT_NE(msg.find("--set: rl.batch_size: must be in [1, 100], found -3"), std::string::npos) << msg;
  msg = input_error_of([&] { c.get<double>("rl.reward.step", 0.01); });
  EXPECT_NE(msg.find("--set: rl.reward.step"), std::string::npos) << msg;
  msg = input_error_of([&] { c.get<int>("rl.steps", 1); });
  EXPECT_NE(msg.find("q.yaml: rl.steps"), std::string::npos) << msg;
  EXPECT_EQ(c.origin_of("rl.batch_sizes"), "q.yaml");
}

TEST(Config, AllowedSubtreesAreNotReported) {
  Config c = Config::from_text("rl:\n  batch: 128\ncollect: {length: 5}\n", "q.yaml");
  c.get<int>("collect.length", 1);
  c.allow_subtree("rl");
  EXPECT_NO_THROW(c.check_all_keys_known());
}

TEST(Config, InvalidYamlIsAnInputError) {
  EXPECT_THROW(Config::from_text("a: [1, 2\n", "bad.yaml"), InputError);
  EXPECT_THROW(Config::load_file("/nonexistent/x.yaml"), InputError);
}

TEST(Config, NonFiniteNumbersAndNegativeUnsignedValuesAreErrors) {
  Config c = Config::from_text("a: .nan\nb: -.inf\nc: [1, .inf]\nd: -5\ne: 2.5e3\n", "n.yaml");
  std::string msg = input_error_of([&] { c.get<double>("a", 1.0); });
  EXPECT_NE(msg.find("n.yaml: a (line 1): expected a finite number, found '.nan'"), std::string::npos) << msg;
  EXPECT_NE(input_error_of([&] { c.get<double>("b", 1.0); }).find("finite"), std::string::npos);
  EXPECT_NE(input_error_of([&] { c.get<std::vector<double>>("c", {}); }).find("finite"), std::string::npos);
  msg = input_error_of([&] { c.get<uint64_t>("d", 1); });
  EXPECT_NE(msg.find("expected a non-negative integer, found '-5'"), std::string::npos) << msg;
  EXPECT_EQ(c.get<int64_t>("d", 1), -5);
  EXPECT_DOUBLE_EQ(c.get<double>("e", 0.0), 2500.0);
}

// Found by the fuzz target (tests/fuzz): YAML's complex keys and a scalar where a section belongs ended in
// yaml-cpp's own exceptions ("bad conversion", "operator[] call on a scalar"), not an error naming the file.
TEST(Config, ComplexKeysAndScalarSectionsAreNamedErrors) {
  std::string msg = dcuprl::testing::input_error_of(
      [] { Config::from_text("collect:\n  ? [a, b]\n  : 1\n", "w.yaml").check_all_keys_known(); });
  EXPECT_NE(msg.find("w.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("collect"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a plain name"), std::string::npos) << msg;
  msg = dcuprl::testing::input_error_of([] { Config::from_text("reward: 5\n", "w.yaml").get<double>("reward.step", 0.01); });
  EXPECT_NE(msg.find("w.yaml: reward: expected a mapping"), std::string::npos) << msg;
  msg = dcuprl::testing::input_error_of([] { Config::from_text("meshes: 5\n", "w.yaml").get<double>("meshes[0].scale", 1.0); });
  EXPECT_NE(msg.find("w.yaml"), std::string::npos) << msg;
  Config c = Config::from_text("reward: 5\n", "w.yaml");
  msg = dcuprl::testing::input_error_of([&] { c.set_override("reward.kind=speed"); });
  EXPECT_NE(msg.find("--set reward.kind=speed"), std::string::npos) << msg;
  msg = dcuprl::testing::input_error_of([&] { c.set_override("meshes[x].scale=2"); });
  EXPECT_NE(msg.find("meshes[x]"), std::string::npos) << msg;
}

// Names go into JSON, the registry and the report: text that is not UTF-8 is bad input naming the key.
TEST(Config, TextThatIsNotUtf8IsAnInputErrorNamingTheKey) {
  const Config ok = Config::from_text("name: \"caf\xC3\xA9 \xF0\x9F\x9A\x81\"\n", "w.yaml");
  EXPECT_EQ(ok.get<std::string>("name", ""), "caf\xC3\xA9 \xF0\x9F\x9A\x81");
  for (const std::string& bad : {std::string("\xFF"), std::string("caf\xC3"), std::string("\xC0\xAF"),
                                std::string("\xED\xA0\x80"), std::string("\xF4\x90\x80\x80")}) {
    const Config c = Config::from_text("name: \"" + bad + "\"\n", "w.yaml");
    try {
      c.get<std::string>("name", "");
      FAIL() << "accepted bytes " << bad.size();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("w.yaml: name (line 1): not UTF-8 text"), std::string::npos) << e.what();
    }
  }
}

// A command-line value that a later --set (or a stage's flag) replaces is still checked when its key is read.
TEST(Config, ACommandLineValueThatIsReplacedIsStillChecked) {
  Config c;
  c.set_override("depth.pretrain.iterations=abc");
  c.set_override("depth.pretrain.iterations=5");
  EXPECT_THROW(c.get<int64_t>("depth.pretrain.iterations", 1), InputError);
  Config r;
  r.set_override("depth.batch_size=-4");
  r.set_override("depth.batch_size=2");
  try {
    r.get_in_range<int>("depth.batch_size", 1, 1, 4096);
    FAIL() << "a replaced value out of range passed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--set: depth.batch_size: must be in [1, 4096], found -4"), std::string::npos) << e.what();
  }
  Config fine;
  fine.set_override("rl.steps=100");
  fine.set_override("rl.steps=200");
  EXPECT_EQ(fine.get_in_range<int64_t>("rl.steps", 1, 1, 1e9), 200);
  EXPECT_EQ(Config(fine).get<int64_t>("rl.steps", 1), 200);
}
