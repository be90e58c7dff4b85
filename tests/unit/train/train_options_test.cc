#include "train/train_options.h"

#include "test_support.h"

#include "util/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace eogs::train {
namespace {

using ::testing::HasSubstr;
using Json = nlohmann::json;

Json ReadJson(const std::filesystem::path& p) {
  std::ifstream in(p);
  return Json::parse(in);
}

void Write(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(TrainOptions, DefaultsAreTheEogsPresetAndPassCheck) {
  const TrainOptions o;
  EXPECT_EQ(o.iterations, 5000);
  EXPECT_EQ(o.seed, 1337u);
  EXPECT_EQ(o.mode, "rgb");
  EXPECT_DOUBLE_EQ(o.lr_position, 1.6e-4);
  EXPECT_DOUBLE_EQ(o.adam_eps, 1e-15);
  EXPECT_EQ(o.FeatureDim(), 3);
  EXPECT_NO_THROW(o.Check());
}

TEST(TrainOptions, SchemaDefaultsEqualTheStruct) {
  const Json schema = ReadJson(test::SourceDir() / "schemas/train_config.schema.json");
  const Json& props = schema["properties"]["train"]["properties"];
  const Json defaults = Json::parse(TrainOptionsJson(TrainOptions{}));
  EXPECT_EQ(props.size(), defaults.size());
  for (const std::string& name : TrainOptionNames()) {
    ASSERT_TRUE(props.contains(name)) << name << " missing from the schema";
    EXPECT_EQ(props[name]["default"], defaults[name]) << name;
  }
  EXPECT_EQ(schema["properties"]["schema_version"]["default"], kTrainConfigSchemaVersion);
}

TEST(TrainOptions, ExampleConfigsValidateAndLoad) {
  for (const char* name : {"train_eogs.json", "train_eogs_3pan.json", "train_quick.json"}) {
    const auto path = test::SourceDir() / "examples/configs" / name;
    const test::CommandResult r = test::ValidateAgainstSchema(path, "train_config.schema.json");
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
    EXPECT_NO_THROW(ReadTrainConfig(path.string())) << name;
  }
}

TEST(TrainOptions, ConfigOverridesDefaultsAndSetOverridesConfig) {
  test::TempDir dir;
  Write(dir / "c.json",
        R"({"schema_version": "1.0", "train": {"iterations": 700, "mode": "3pan"}})");
  TrainOptions o = ReadTrainConfig((dir / "c.json").string());
  EXPECT_EQ(o.iterations, 700);
  EXPECT_EQ(o.mode, "3pan");
  EXPECT_EQ(o.seed, 1337u);
  ApplyTrainOverride("train.iterations=500", &o);
  ApplyTrainOverride("train.sun_render_scale=0.5", &o);
  ApplyTrainOverride("train.mode=pan1", &o);
  EXPECT_EQ(o.iterations, 500);
  EXPECT_DOUBLE_EQ(o.sun_render_scale, 0.5);
  EXPECT_EQ(o.FeatureDim(), 1);
}

TEST(TrainOptions, PresetsAreTheEogsDefaultsAndEogspp) {
  EXPECT_EQ(TrainOptionsJson(PresetOptions("eogs")), TrainOptionsJson(TrainOptions{}));
  const TrainOptions pp = PresetOptions("eogspp");
  EXPECT_EQ(pp.iterations, 40000);
  EXPECT_EQ(pp.mode, "3pan");
  EXPECT_EQ(pp.pan_from_rgb, "bands");
  EXPECT_EQ(pp.opacity_reset_interval, 3000);
  EXPECT_DOUBLE_EQ(pp.opacity_reset_value, 0.05);
  EXPECT_DOUBLE_EQ(TrainOptions{}.opacity_reset_value, 0.01);
  EXPECT_EQ(pp.early_stop_patience * pp.early_stop_check_every, 6000);
  EXPECT_TRUE(pp.early_stop_at_cycle_end);
  EXPECT_FALSE(TrainOptions{}.early_stop_at_cycle_end);
  EXPECT_EQ(pp.flow_estimator, "dis");
  EXPECT_EQ(pp.flow_dis_preset, "medium");
  EXPECT_EQ(pp.flow_reduction, "median");
  EXPECT_EQ(pp.flow_start_iteration, 1500);
  EXPECT_EQ(pp.flow_frame, "scene");
  EXPECT_DOUBLE_EQ(pp.flow_smoothing, 0.2);
  EXPECT_DOUBLE_EQ(TrainOptions{}.flow_smoothing, 1.0);
  EXPECT_DOUBLE_EQ(pp.prune_translucent_below, 0.1);
  EXPECT_DOUBLE_EQ(TrainOptions{}.prune_translucent_below, 0.2);
  EXPECT_FALSE(pp.learn_wv);
  EXPECT_NO_THROW(pp.Check());
  // The example config of the preset gives the same options over the EOGS defaults.
  const auto path = test::SourceDir() / "examples/configs/train_eogspp.json";
  EXPECT_EQ(test::ValidateAgainstSchema(path, "train_config.schema.json").exit_code, 0);
  EXPECT_EQ(TrainOptionsJson(ReadTrainConfig(path.string())), TrainOptionsJson(pp));
  EXPECT_THROW(PresetOptions("eogs2"), ConfigError);
}

TEST(TrainOptions, BooleanAndFlowOptionsParseAndCheck) {
  TrainOptions o;
  ApplyTrainOverride("train.learn_wv=true", &o);
  EXPECT_TRUE(o.learn_wv);
  ApplyTrainOverride("train.flow_estimator=phase_correlate", &o);
  EXPECT_NO_THROW(o.Check());
  try {
    ApplyTrainOverride("train.learn_wv=1", &o);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'train.learn_wv' must be true or false"));
  }
  o.flow_estimator = "raft";
  try {
    o.Check("c.json");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'train.flow_estimator' must be one of none, dis"));
    EXPECT_THAT(e.what(), HasSubstr("[c.json]"));
  }
  o = TrainOptions{};
  o.opacity_reset_value = 1.0;
  EXPECT_THROW(o.Check(), ConfigError);
  o = TrainOptions{};
  ApplyTrainOverride("train.image_downsample=2", &o);
  EXPECT_NO_THROW(o.Check());
  o.image_downsample = 0;
  EXPECT_THROW(o.Check(), ConfigError);
  o = TrainOptions{};
  ApplyTrainOverride("train.target_gain=0.35", &o);
  EXPECT_EQ(o.target_gain, 0.35);
  EXPECT_NO_THROW(o.Check());
  for (const double bad : {0.0, -0.5, 1.5}) {
    o.target_gain = bad;
    try {
      o.Check();
      FAIL();
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr("'train.target_gain' must be in (0, 1]"));
    }
  }
  o = TrainOptions{};
  ApplyTrainOverride("train.flow_dis_refinement_iterations=0", &o);
  EXPECT_EQ(o.flow_dis_refinement_iterations, 0);
  EXPECT_NO_THROW(o.Check());
  o.flow_dis_refinement_iterations = -2;
  try {
    o.Check();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'train.flow_dis_refinement_iterations' must be >= -1"));
  }
  o = TrainOptions{};
  ApplyTrainOverride("train.flow_smoothing=0.25", &o);
  EXPECT_EQ(o.flow_smoothing, 0.25);
  EXPECT_NO_THROW(o.Check());
  for (const double bad : {0.0, 1.5}) {
    o.flow_smoothing = bad;
    try {
      o.Check();
      FAIL() << bad;
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr("'train.flow_smoothing' must be in (0, 1]"));
    }
  }
}

TEST(TrainOptions, ErrorsNameTheKeyAndTheFile) {
  test::TempDir dir;
  const std::string path = (dir / "bad.json").string();
  Write(path, R"({"train": {"iteratons": 5}})");
  try {
    ReadTrainConfig(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'train.iteratons'"));
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr("iterations"));  // the allowed keys are listed
  }
  Write(path, R"({"train": {"iterations": -5}})");
  try {
    ReadTrainConfig(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'train.iterations' must be >= 1, got -5 [" + path + "]"));
  }
  Write(path, R"({"train": {"lambda_dssim": "high"}})");
  EXPECT_THROW(ReadTrainConfig(path), ConfigError);
  TrainOptions o;
  EXPECT_THROW(ApplyTrainOverride("train.nope=1", &o), ConfigError);
  EXPECT_THROW(ApplyTrainOverride("train.iterations=abc", &o), ConfigError);
  EXPECT_THROW(ApplyTrainOverride("iterations=3", &o), ConfigError);
  o.mode = "rgbn";
  try {
    o.Check("--set");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'train.mode' must be one of rgb, 3pan, pan1"));
  }
}

}  // namespace
}  // namespace eogs::train
