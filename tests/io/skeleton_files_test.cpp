// Skeleton files: *.skel.json round trip and the exports (VTK, SWC, Slicer markups, CSV).

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "skelnav/core/error.hpp"
#include "skelnav/io/skeleton_exports.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

Skeleton two_path_skeleton() {
  Skeleton s;
  s.volume.dims = {10, 12, 14};
  s.volume.spacing_mm = {0.7, 0.7, 1.25};
  s.volume.origin_mm = {-100.5, 20.25, 3};
  s.volume.direction = {0, 1, 0, -1, 0, 0, 0, 0, 1};
  SkeletonPath main;
  for (int k = 5; k >= 1; --k) {
    main.ijk.push_back({4, 4, k});
    main.xyz_mm.push_back(s.volume.index_to_mm({4, 4, double(k)}));
    main.radius_mm.push_back(1.5 + 0.1 * k);
    main.dfs_mm.push_back(1.25 * (k - 1));
  }
  SkeletonPath branch;
  branch.id = 1;
  branch.level = 1;
  branch.parent = 0;
  branch.parent_index = 2;  // attaches at (4,4,3)
  for (int i = 7; i >= 4; --i) {
    branch.ijk.push_back({i, 4, 3});
    branch.xyz_mm.push_back(s.volume.index_to_mm({double(i), 4, 3}));
    branch.radius_mm.push_back(1.0);
    branch.dfs_mm.push_back(2.5 + 0.7 * (i - 4));
  }
  s.paths = {main, branch};
  s.source_ijk = {4, 4, 1};
  s.end_ijk = {4, 4, 5};
  s.region_voxels = 321;
  s.options["levels"] = "1";
  s.options["edge_cost"] = "\"inverse-dfb\"";
  s.timings_s["mcs"] = 0.5;
  return s;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SkeletonJson, RoundTripKeepsEverything) {
  const fs::path file = testing::scratch_dir() / "s.skel.json";
  const Skeleton s = two_path_skeleton();
  write_skeleton_json(s, file);
  const Skeleton r = read_skeleton_json(file);
  EXPECT_TRUE(same_grid(r.volume, s.volume, 1e-12));
  EXPECT_EQ(r.source_ijk, s.source_ijk);
  EXPECT_EQ(r.end_ijk, s.end_ijk);
  ASSERT_EQ(r.paths.size(), 2u);
  for (size_t p = 0; p < 2; ++p) {
    EXPECT_EQ(r.paths[p].ijk, s.paths[p].ijk);
    EXPECT_EQ(r.paths[p].xyz_mm, s.paths[p].xyz_mm);
    EXPECT_EQ(r.paths[p].radius_mm, s.paths[p].radius_mm);
    EXPECT_EQ(r.paths[p].dfs_mm, s.paths[p].dfs_mm);
    EXPECT_EQ(r.paths[p].parent, s.paths[p].parent);
    EXPECT_EQ(r.paths[p].parent_index, s.paths[p].parent_index);
    EXPECT_EQ(r.paths[p].level, s.paths[p].level);
  }
  EXPECT_EQ(r.region_voxels, 321);
  EXPECT_EQ(r.options.at("edge_cost"), "\"inverse-dfb\"");
  // The layout of DESIGN.md: format, version, options as JSON values, stats.
  const auto doc = nlohmann::json::parse(slurp(file));
  EXPECT_EQ(doc["format"], "skelnav-skeleton");
  EXPECT_EQ(doc["version"], 1);
  EXPECT_EQ(doc["options"]["levels"], 1);
  EXPECT_TRUE(doc["paths"][0]["parent"].is_null());
  // Timings differ from run to run: they stay out of the file.
  EXPECT_EQ(doc["stats"]["region_voxels"], 321);
  EXPECT_FALSE(doc["stats"].contains("timings_s"));
}

TEST(SkeletonJson, LinksRoundTripAndAreDrawnByTheExports) {
  const fs::path dir = testing::scratch_dir();
  Skeleton s = two_path_skeleton();
  SkeletonLink link{1, 0, 0, 4, {{7, 4, 3}, {6, 4, 4}, {5, 4, 5}}, {}, {1.0, 1.5, 2.0}};
  for (const Index3& v : link.ijk) link.xyz_mm.push_back(s.volume.index_to_mm(to_vec3(v)));
  s.links = {link};
  write_skeleton_json(s, dir / "l.skel.json");
  const Skeleton r = read_skeleton_json(dir / "l.skel.json");
  ASSERT_EQ(r.links.size(), 1u);
  EXPECT_EQ(r.links[0].path_a, 1);
  EXPECT_EQ(r.links[0].index_b, 4);
  EXPECT_EQ(r.links[0].ijk, link.ijk);
  EXPECT_EQ(r.links[0].radius_mm, link.radius_mm);
  // The branch's tip (its first point) ends at the link: not a free end; E (path 0's first
  // point, 4 points from the link's other end) is.
  EXPECT_TRUE(r.end_is_linked(1));
  EXPECT_FALSE(r.end_is_linked(0));
  // A file without "links" (written before they existed) reads with none.
  {
    auto doc = nlohmann::json::parse(slurp(dir / "l.skel.json"));
    doc.erase("links");
    std::ofstream(dir / "old.skel.json") << doc.dump();
    EXPECT_TRUE(read_skeleton_json(dir / "old.skel.json").links.empty());
    // A link naming a point that does not exist is refused.
    doc["links"] = nlohmann::json::parse(slurp(dir / "l.skel.json"))["links"];
    doc["links"][0]["index_a"] = 99;
    std::ofstream(dir / "bad.skel.json") << doc.dump();
    EXPECT_THROW(read_skeleton_json(dir / "bad.skel.json"), InputError);
  }
  // The exports draw it: a VTK cell of level -1, a magenta markups curve, CSV rows of path -1.
  write_skeleton_vtk(s, dir / "l.vtk");
  EXPECT_NE(slurp(dir / "l.vtk").find("LINES 3 "), std::string::npos);
  write_skeleton_markups(s, dir / "l.mrk.json");
  EXPECT_NE(slurp(dir / "l.mrk.json").find("\"Link-1\""), std::string::npos);
  write_skeleton_csv(s, dir / "l.csv");
  EXPECT_NE(slurp(dir / "l.csv").find("\n-1,-1,1,0,7,4,3,"), std::string::npos);
}

TEST(SkeletonJson, BadFilesAreClearErrors) {
  const fs::path dir = testing::scratch_dir();
  EXPECT_THROW(read_skeleton_json(dir / "missing.skel.json"), InputError);
  std::ofstream(dir / "garbage.skel.json") << "{not json";
  EXPECT_THROW(read_skeleton_json(dir / "garbage.skel.json"), InputError);
  std::ofstream(dir / "other.skel.json") << R"({"format": "something-else", "version": 1})";
  EXPECT_THROW(read_skeleton_json(dir / "other.skel.json"), InputError);
  std::ofstream(dir / "future.skel.json") << R"({"format": "skelnav-skeleton", "version": 7})";
  EXPECT_THROW(read_skeleton_json(dir / "future.skel.json"), InputError);
  std::ofstream(dir / "broken.skel.json") << R"({"format": "skelnav-skeleton", "version": 1, "volume": {}})";
  EXPECT_THROW(read_skeleton_json(dir / "broken.skel.json"), InputError);
  // A point moved in xyz_mm but not in ijk (an edit): the two would disagree on where the path is.
  Skeleton edited = two_path_skeleton();
  edited.paths[1].xyz_mm[2] = edited.paths[1].xyz_mm[2] + Vec3{0, 0.5, 0};
  write_skeleton_json(edited, dir / "edited.skel.json");
  try {
    read_skeleton_json(dir / "edited.skel.json");
    ADD_FAILURE() << "an edited point was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("point 2 of path 1 has xyz_mm"), std::string::npos) << e.what();
  }
}

// Issue 28: a broken or hostile file is refused with what is wrong, never half-used.
TEST(SkeletonJson, InconsistentFilesAreRefusedNamingTheField) {
  const fs::path dir = testing::scratch_dir();
  write_skeleton_json(two_path_skeleton(), dir / "good.skel.json");
  const nlohmann::json good = nlohmann::json::parse(slurp(dir / "good.skel.json"));
  ASSERT_NO_THROW(read_skeleton_json(dir / "good.skel.json"));
  struct Breakage {
    const char* name;
    std::function<void(nlohmann::json&)> edit;
    const char* message;  // a part of the refusal's text
  };
  const std::vector<Breakage> cases = {
      {"format a number", [](auto& d) { d["format"] = 5; }, "\"format\" is not"},
      {"version a string", [](auto& d) { d["version"] = "1"; }, "format version \"1\""},
      {"a gap in a path", [](auto& d) { d["paths"][1]["ijk"][1] = {0, 0, 0}; }, "are not neighbouring voxels"},
      {"a point off the grid", [](auto& d) { d["paths"][0]["ijk"][0] = {4, 4, 99}; }, "outside the grid"},
      {"parent not earlier", [](auto& d) { d["paths"][1]["parent"] = 1; }, "a branch's parent is an earlier path"},
      {"parent index outside", [](auto& d) { d["paths"][1]["parent_index"] = 9; }, "outside its parent's 5 points"},
      {"level skips", [](auto& d) { d["paths"][1]["level"] = 3; }, "its parent's level + 1 is 1"},
      {"detached branch", [](auto& d) { d["paths"][1]["parent_index"] = 3; }, "does not end at point 3"},
      {"negative radius", [](auto& d) { d["paths"][0]["radius_mm"][1] = -1; }, "radius_mm"},
      {"id out of order", [](auto& d) { d["paths"][1]["id"] = 5; }, "ids must be 0, 1, 2"},
      {"fractional index", [](auto& d) { d["source_ijk"][0] = 1.5; }, "whole number"},
      {"huge index", [](auto& d) { d["end_ijk"][2] = 1e20; }, "whole number"},
      {"source off the grid", [](auto& d) { d["source_ijk"] = {4, 4, -1}; }, "\"source_ijk\""},
      {"zero spacing", [](auto& d) { d["volume"]["spacing"][1] = 0; }, "\"spacing\""},
      {"flat direction", [](auto& d) { d["volume"]["direction"] = {1, 0, 0, 1, 0, 0, 0, 0, 1}; }, "\"direction\""},
  };
  for (const Breakage& c : cases) {
    nlohmann::json doc = good;
    c.edit(doc);
    const fs::path file = dir / (std::string(c.name) + ".skel.json");
    std::ofstream(file) << doc.dump();
    try {
      read_skeleton_json(file);
      ADD_FAILURE() << c.name << ": read";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << c.name << ": " << e.what();
    }
  }
  // Nested 100,000 levels deep inside the options (the text once overflowed the stack), and a
  // number beyond double's range: refused, not a crash or an internal error.
  std::string text = slurp(dir / "good.skel.json");
  const size_t options = text.find("\"options\": {");
  ASSERT_NE(options, std::string::npos);
  std::ofstream(dir / "deep.skel.json")
      << text.substr(0, options + 12) + "\"deep\": " + std::string(100000, '[') + std::string(100000, ']') + "," +
             text.substr(options + 12);
  EXPECT_THROW(read_skeleton_json(dir / "deep.skel.json"), InputError);
  std::ofstream(dir / "huge.skel.json") << text.substr(0, options + 12) + "\"x\": 1e999," + text.substr(options + 12);
  EXPECT_THROW(read_skeleton_json(dir / "huge.skel.json"), InputError);
  // Only regular files: a folder is refused at once (a FIFO would block the reader forever).
  fs::create_directory(dir / "folder.skel.json");
  EXPECT_THROW(read_skeleton_json(dir / "folder.skel.json"), InputError);
}

TEST(SkeletonJson, FailedWriteLeavesNoFile) {
  const fs::path dir = testing::scratch_dir();
  EXPECT_ANY_THROW(write_skeleton_json(two_path_skeleton(), dir / "no-such-folder" / "s.skel.json"));
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(SkeletonExports, VtkHasEveryPointAndOneLinePerPath) {
  const fs::path file = testing::scratch_dir() / "s.vtk";
  write_skeleton_vtk(two_path_skeleton(), file);
  const std::string text = slurp(file);
  EXPECT_NE(text.find("DATASET POLYDATA"), std::string::npos);
  EXPECT_NE(text.find("POINTS 9 double"), std::string::npos);
  EXPECT_NE(text.find("LINES 2 11"), std::string::npos);
  EXPECT_NE(text.find("SCALARS radius_mm double 1"), std::string::npos);
  EXPECT_NE(text.find("SCALARS dfs_mm double 1"), std::string::npos);
}

TEST(SkeletonExports, SwcIsATreeRootedAtTheSource) {
  const fs::path file = testing::scratch_dir() / "s.swc";
  const Skeleton s = two_path_skeleton();
  write_skeleton_swc(s, file);
  std::ifstream in(file);
  std::string line;
  std::vector<std::array<double, 7>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::array<double, 7> r{};
    for (double& v : r) ls >> v;
    rows.push_back(r);
  }
  ASSERT_EQ(rows.size(), 5u + 3u);  // the branch's attachment point is shared
  EXPECT_EQ(rows[0][6], -1);
  const Vec3 source = s.volume.index_to_mm(to_vec3(s.source_ijk));
  EXPECT_NEAR(rows[0][2], source.x, 1e-9);
  for (size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][0], static_cast<double>(i + 1));
    EXPECT_GE(rows[i][6], 1);
    EXPECT_LT(rows[i][6], rows[i][0]) << "parents come first";
  }
  // The branch's first point (next to the attachment) hangs off the attachment (4,4,3): SWC id 3.
  EXPECT_EQ(rows[5][6], 3);
  EXPECT_EQ(rows[5][1], 6);  // type 5 + level 1
}

TEST(SkeletonExports, MarkupsAreLpsCurvesOnePerPath) {
  const fs::path file = testing::scratch_dir() / "s.mrk.json";
  const Skeleton s = two_path_skeleton();
  write_skeleton_markups(s, file);
  const auto doc = nlohmann::json::parse(slurp(file));
  ASSERT_EQ(doc["markups"].size(), 2u);
  for (size_t p = 0; p < 2; ++p) {
    const auto& m = doc["markups"][p];
    EXPECT_EQ(m["type"], "Curve");
    EXPECT_EQ(m["coordinateSystem"], "LPS");
    ASSERT_EQ(m["controlPoints"].size(), s.paths[p].xyz_mm.size());
    EXPECT_EQ(m["controlPoints"][0]["position"][0].get<double>(), s.paths[p].xyz_mm[0].x);
  }
}

TEST(SkeletonExports, CsvHasOneRowPerPoint) {
  const fs::path file = testing::scratch_dir() / "s.csv";
  write_skeleton_csv(two_path_skeleton(), file);
  std::ifstream in(file);
  std::string line;
  int rows = 0;
  std::getline(in, line);
  EXPECT_EQ(line, "path_id,level,parent,point_index,i,j,k,x_mm,y_mm,z_mm,radius_mm,dfs_mm");
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 9);
}

}  // namespace
}  // namespace skelnav
