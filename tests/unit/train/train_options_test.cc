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
