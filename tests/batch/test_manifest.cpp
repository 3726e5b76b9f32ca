#include "batch/manifest.h"
#include "batch/hash.h"
#include "batch/json_check.h"
#include "core/errors.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace rfeps::batch {
namespace {

using nlohmann::json;
using test::expect_error;

class ManifestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    test::write_file(dir / "meshes/a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    test::write_file(dir / "meshes/a.yml", "curves: []\n");
    test::write_file(dir / "clouds/s.xyz", "0 0 0\n");
  }
  Manifest parse(const std::string& text) {
    return parse_manifest(json::parse(text), "configs/x.json", dir.str());
  }
  test::TempDir dir;
};

TEST_F(ManifestTest, ParsesAllKindsAndResolvesRelativePaths) {
  const Manifest m = parse(R"({"name": "ds", "models": [
      {"name": "a", "mesh": "meshes/a.off", "features": "meshes/a.yml"},
      {"name": "cube", "shape": "cube"},
      {"name": "scan", "cloud": "clouds/s.xyz"}]})");
  EXPECT_EQ(m.name, "ds");
  ASSERT_EQ(m.models.size(), 3u);
  EXPECT_EQ(m.models[0].kind, ModelSpec::Kind::Mesh);
  EXPECT_EQ(m.models[0].path, dir / "meshes/a.off");
  EXPECT_EQ(m.models[0].features, dir / "meshes/a.yml");
  EXPECT_EQ(m.models[0].file_hash, to_hex(fnv1a64(test::read_file(dir / "meshes/a.off"))));
  EXPECT_EQ(m.models[0].features_hash, to_hex(fnv1a64("curves: []\n")));
  EXPECT_EQ(m.models[1].kind, ModelSpec::Kind::Shape);
  EXPECT_EQ(m.models[1].shape, "cube");
  EXPECT_TRUE(m.models[1].path.empty());
  EXPECT_EQ(m.models[2].kind, ModelSpec::Kind::Cloud);
  EXPECT_FALSE(m.models[2].has_ground_truth());
  // identity: content hashes, not paths
  EXPECT_FALSE(m.models[0].identity().contains("path"));
  EXPECT_TRUE(m.models[0].to_json().contains("path"));
}

TEST_F(ManifestTest, LoadResolvesAgainstManifestFolder) {
  test::write_file(dir / "meshes/list.json", R"({"models": [{"name": "a", "mesh": "a.off"}]})");
  const Manifest m = load_manifest(dir / "meshes/list.json");
  EXPECT_EQ(m.name, "list");  // defaults to the file stem
  EXPECT_EQ(m.models[0].path, dir / "meshes/a.off");
  EXPECT_THROW(load_manifest(dir / "nope.json"), IoError);
  test::write_file(dir / "bad.json", "{\"models\": [");
  expect_error([&] { load_manifest(dir / "bad.json"); }, {dir / "bad.json", "invalid JSON"});
}

TEST_F(ManifestTest, EveryErrorNamesFileAndKeyPath) {
  expect_error([&] { parse(R"({"models": [{"name": "a", "mesh": "a.off"}]})"); },
               {"configs/x.json: models[0].mesh: file 'a.off' does not exist"});
  expect_error([&] { parse(R"({"models": [{"name": "c", "shape": "cube"}, {"name": "b", "mesh": "meshes/zz.obj"}]})"); },
               {"configs/x.json: models[1].mesh: file 'meshes/zz.obj' does not exist"});
  expect_error([&] { parse(R"({"models": []})"); }, {"configs/x.json: models: empty list"});
  expect_error([&] { parse(R"({"models": {}})"); }, {"configs/x.json: models: expected an array, got an object"});
  expect_error([&] { parse(R"({"name": "d"})"); }, {"configs/x.json: missing key 'models'"});
  expect_error([&] { parse(R"({"models": [{"name": "c", "shape": "cube"}], "extra": 1})"); },
               {"configs/x.json: extra: unknown key"});
  expect_error([&] { parse(R"({"models": [{"name": "c", "shape": "cube", "colour": "red"}]})"); },
               {"configs/x.json: models[0].colour: unknown key"});
  expect_error([&] { parse(R"({"models": [{"name": 3, "shape": "cube"}]})"); },
               {"configs/x.json: models[0].name: expected a string, got a number"});
  expect_error([&] { parse(R"({"models": [{"name": "c", "shape": 7}]})"); },
               {"configs/x.json: models[0].shape: expected a string, got a number"});
  expect_error([&] { parse(R"({"models": [{"shape": "cube"}]})"); }, {"configs/x.json: models[0]: missing key 'name'"});
  expect_error([&] { parse(R"({"models": [{"name": "c", "shape": "cube"}, {"name": "c", "shape": "block"}]})"); },
               {"configs/x.json: models[1].name: duplicate model name 'c'"});
  expect_error([&] { parse(R"({"models": [{"name": "c"}]})"); },
               {"configs/x.json: models[0]: needs exactly one of 'mesh', 'shape', 'cloud' (got 0)"});
  expect_error([&] { parse(R"({"models": [{"name": "c", "shape": "cube", "mesh": "meshes/a.off"}]})"); },
               {"models[0]: needs exactly one of 'mesh', 'shape', 'cloud' (got 2)"});
  expect_error([&] { parse(R"({"models": [{"name": "c", "shape": "cube", "features": "meshes/a.yml"}]})"); },
               {"models[0].features: only allowed together with 'mesh'"});
  expect_error([&] { parse(R"({"models": [{"name": "a", "mesh": "meshes/a.off", "features": "meshes/nope.yml"}]})"); },
               {"models[0].features: file 'meshes/nope.yml' does not exist"});
  expect_error([&] { parse(R"({"models": [{"name": "a", "mesh": "meshes/a.yml"}]})"); },
               {"models[0].mesh: 'meshes/a.yml' is not a mesh file"});
  expect_error([&] { parse(R"({"models": [{"name": "a", "mesh": "meshes/a.off", "features": "meshes/a.off"}]})"); },
               {"models[0].features: 'meshes/a.off' is not an ABC feature file"});
  expect_error([&] { parse(R"({"models": [{"name": "s", "cloud": "meshes/a.off"}]})"); },
               {"models[0].cloud: 'meshes/a.off' is not a point cloud file"});
  expect_error([&] { parse(R"({"models": [{"name": "a/b", "shape": "cube"}]})"); },
               {"models[0].name: 'a/b' is not usable as a folder name"});
  expect_error([&] { parse(R"({"models": [{"name": "..", "shape": "cube"}]})"); },
               {"models[0].name: '..' must not start with '.'"});
  expect_error([&] { parse(R"({"models": [{"name": "", "shape": "cube"}]})"); }, {"models[0].name: must not be empty"});
  expect_error([&] { parse(R"([1, 2])"); }, {"configs/x.json: expected an object, got an array"});
  test::write_file(dir / "meshes/sub/x.obj", "");
  std::filesystem::create_directories(dir / "meshes/dir.obj");
  expect_error([&] { parse(R"({"models": [{"name": "a", "mesh": "meshes/dir.obj"}]})"); },
               {"models[0].mesh: 'meshes/dir.obj' is not a regular file"});
}

TEST_F(ManifestTest, ShapeCheckerErrorsAreLocated) {
  const auto check = [](const std::string& s) {
    if (s != "cube") throw InvalidInputError("unknown built-in shape '" + s + "'");
  };
  const Manifest ok = parse_manifest(json::parse(R"({"models": [{"name": "c", "shape": "cube"}]})"), "m.json",
                                     dir.str(), check);
  EXPECT_EQ(ok.models.size(), 1u);
  expect_error([&] {
    parse_manifest(json::parse(R"({"models": [{"name": "c", "shape": "cube"}, {"name": "t", "shape": "torus"}]})"),
                   "m.json", dir.str(), check);
  }, {"m.json: models[1].shape: unknown built-in shape 'torus'"});
}

}  // namespace
}  // namespace rfeps::batch
