// The agent checkpoint module: state.json written and read back, its checks, the agent's frames and
// the depth model it names.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/sha256.h"
#include "rl_train/agent_checkpoint.h"
#include "rl_train/rl_trainer.h"

using namespace dcuprl;
namespace fs = std::filesystem;

namespace {

// An agent folder <tmp>/<name>/agent with a depth model beside it, <tmp>/<name>/depth/model.pt.
struct AgentFolder {
  fs::path root, agent, model;
  explicit AgentFolder(const std::string& name) {
    root = fs::path(DCUPRL_TEST_TMP) / ("agent_checkpoint_" + name);
    fs::remove_all(root);
    agent = root / "agent";
    model = root / "depth" / "model.pt";
    fs::create_directories(agent / "checkpoint");
    fs::create_directories(model.parent_path());
    std::ofstream(model) << "a depth model";
  }
  AgentIdentity identity() const {
    AgentIdentity a;
    a.method = "depth_cuprl";
    a.world = "stage1";
    a.depth_source = "model";
    a.seed = 3;
    a.max_episode_steps = 500;
    a.action_repeat = 4;
    a.obs_size = 32;
    a.crop = 28;
    a.config_json = R"({"rl":{"steps":10}})";
    a.depth_model = model.string();
    a.depth_model_sha256 = sha256_file(model.string());
    return a;
  }
  void write(const AgentIdentity& a, int64_t step) const {
    write_checkpoint_state((agent / "checkpoint").string(), agent.string(), a, nlohmann::json{{"step", step}});
  }
  nlohmann::json state_json() const {
    std::ifstream in(agent / "checkpoint" / "state.json");
    return nlohmann::json::parse(in);
  }
};

}  // namespace

TEST(AgentCheckpoint, StateRoundTripsWithTheDepthModelRelativeToTheAgent) {
  const AgentFolder f("roundtrip");
  const AgentIdentity a = f.identity();
  f.write(a, 1234);
  EXPECT_EQ(f.state_json().at("depth_model"), "../depth/model.pt");  // moves with the folders
  nlohmann::json train_state;
  const AgentIdentity b = read_checkpoint_state(f.agent.string(), &train_state);
  EXPECT_EQ(train_state.at("step"), 1234);
  EXPECT_EQ(b.method, a.method);
  EXPECT_EQ(b.world, a.world);
  EXPECT_EQ(b.depth_source, a.depth_source);
  EXPECT_EQ(b.seed, a.seed);
  EXPECT_EQ(b.max_episode_steps, a.max_episode_steps);
  EXPECT_EQ(b.action_repeat, a.action_repeat);
  EXPECT_EQ(b.obs_size, a.obs_size);
  EXPECT_EQ(b.crop, a.crop);
  EXPECT_EQ(nlohmann::json::parse(b.config_json), nlohmann::json::parse(a.config_json));
  EXPECT_TRUE(fs::equivalent(b.depth_model, f.model));
  EXPECT_EQ(b.depth_model_sha256, a.depth_model_sha256);

  const AgentCheckpoint last = resolve_agent_checkpoint(f.agent.string(), "last");
  EXPECT_EQ(last.step, 1234);
  EXPECT_EQ(last.label, "last (step 1234)");
  EXPECT_EQ(agent_depth_model(last, FrameKind::predicted_depth), last.depth_model);
  EXPECT_EQ(agent_depth_model(last, FrameKind::groundtruth_depth), "");
}

TEST(AgentCheckpoint, AWrongVersionOrAMissingFieldNamesTheFile) {
  const AgentFolder f("bad");
  f.write(f.identity(), 5);
  nlohmann::json j = f.state_json();
  j["version"] = 2;
  std::ofstream(f.agent / "checkpoint" / "state.json") << j.dump();
  try {
    read_checkpoint_state(f.agent.string());
    FAIL() << "version 2 was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("state.json: format \"dcuprl.rl_checkpoint\" version 2"), std::string::npos) << e.what();
  }
  j["version"] = 1;
  j.erase("obs_size");
  std::ofstream(f.agent / "checkpoint" / "state.json") << j.dump();
  try {
    read_checkpoint_state(f.agent.string());
    FAIL() << "a checkpoint without obs_size was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing or malformed field"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("obs_size"), std::string::npos) << e.what();
  }
}

TEST(AgentCheckpoint, TheDepthModelMustBeTheOneTheAgentWasTrainedOn) {
  const AgentFolder f("depth_model");
  AgentIdentity groundtruth = f.identity();
  groundtruth.depth_source = "groundtruth";
  groundtruth.depth_model.clear();
  f.write(f.identity(), 7);
  std::ofstream(f.model) << "another depth model";
  const AgentCheckpoint c = resolve_agent_checkpoint(f.agent.string(), "last");
  EXPECT_THROW(agent_depth_model(c, FrameKind::predicted_depth), InputError);
  fs::remove(f.model);
  EXPECT_THROW(agent_depth_model(c, FrameKind::predicted_depth), InputError);

  f.write(groundtruth, 7);
  const AgentCheckpoint g = resolve_agent_checkpoint(f.agent.string(), "last");
  try {
    agent_depth_model(g, FrameKind::predicted_depth);
    FAIL() << "an agent trained on ground truth was given a depth model";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trained on ground-truth depth"), std::string::npos) << e.what();
  }
}

TEST(AgentCheckpoint, TheFramesFollowTheMethodAndTheDepthSource) {
  EXPECT_EQ(agent_frame_kind(method_spec("curl_rgb"), "model"), FrameKind::rgb);
  EXPECT_EQ(agent_frame_kind(method_spec("depth_cuprl"), "model"), FrameKind::predicted_depth);
  EXPECT_EQ(agent_frame_kind(method_spec("depth_cuprl"), "groundtruth"), FrameKind::groundtruth_depth);
  EXPECT_THROW(agent_frame_kind(method_spec("depth_cuprl"), "lidar"), InputError);
}

TEST(AgentCheckpoint, BestAndAStepNumberPickTheirWeights) {
  const AgentFolder f("which");
  f.write(f.identity(), 300);
  EXPECT_THROW(resolve_agent_checkpoint(f.agent.string(), "best"), InputError);  // no best/ yet
  fs::create_directories(f.agent / "best");
  std::ofstream(f.agent / "best" / "step.txt") << "200\n";
  const AgentCheckpoint best = resolve_agent_checkpoint(f.agent.string(), "best");
  EXPECT_EQ(best.step, 200);
  EXPECT_EQ(fs::path(best.weights_dir).filename(), "best");
  EXPECT_EQ(fs::path(resolve_agent_checkpoint(f.agent.string(), "300").weights_dir).filename(), "checkpoint");
  EXPECT_THROW(resolve_agent_checkpoint(f.agent.string(), "250"), InputError);
  EXPECT_THROW(resolve_agent_checkpoint(f.agent.string(), "soon"), InputError);
}
