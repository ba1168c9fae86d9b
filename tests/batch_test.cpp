// The batch engine (experiments/batch.h) in-process on tiny procedural meshes: complete
// outputs, a failing mesh recorded while the others go on, resumption (skipping what is
// done, redoing a mesh whose record is missing), and outputs that do not depend on --jobs.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/experiments/batch.h"
#include "asperity/io/mesh_io.h"
#include "shapes.h"

namespace asperity {
namespace {
namespace fs = std::filesystem;
namespace ex = asperity::experiments;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// A summary.csv row without its last two columns (seconds, error).
std::string without_seconds(const std::string& row) {
  const size_t error = row.rfind(',');
  return row.substr(0, row.rfind(',', error - 1));
}

class Batch : public ::testing::Test {
 protected:
  void SetUp() override {
    static int counter = 0;
    dir_ = fs::temp_directory_path() /
           ("asperity_batch_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "in");
    write_mesh(input("sphere.off"), shapes::geodesic_sphere(3));
    write_mesh(input("cube.obj"), shapes::cube(3));
    TriMesh bumpy = shapes::geodesic_sphere(4);
    shapes::jitter(bumpy, 0.01, 5);
    write_mesh(input("ok.ply"), bumpy);  // a mesh whose name is a status
    std::ofstream(input("broken.off")) << "OFF\n3 1 0\n0 0 0\n1 0 0\n";  // truncated
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string input(const std::string& name) const { return (dir_ / "in" / name).string(); }
  ex::BatchOptions options(const std::string& out, int jobs = 1) const {
    ex::BatchOptions o;
    o.output_dir = (dir_ / out).string();
    o.roughness.scale = 0.05;
    o.jobs = jobs;
    return o;
  }
  fs::path dir_;
};

TEST_F(Batch, WritesEveryOutputAndSummaries) {
  const std::vector<std::string> inputs = {input("sphere.off"), input("cube.obj")};
  ex::BatchOptions o = options("out");
  o.scales = {0.05, 0.1};
  std::vector<std::string> seen;
  ex::BatchHooks hooks;
  hooks.finished = [&](const ex::BatchMesh& m, size_t done, size_t total) {
    EXPECT_EQ(total, 2u);
    EXPECT_EQ(done, seen.size() + 1);
    seen.push_back(m.name);
  };
  const ex::BatchResult r = ex::run_batch(inputs, o, hooks);
  EXPECT_EQ(seen, (std::vector<std::string>{"sphere", "cube"}));
  ASSERT_EQ(r.meshes.size(), 2u);
  EXPECT_EQ(r.failed(), 0);
  for (const ex::BatchMesh& m : r.meshes) {
    EXPECT_EQ(m.status, ex::BatchStatus::Ok) << m.error;
    EXPECT_GT(m.vertices, 0);
    ASSERT_EQ(m.scales.size(), 2u);
    EXPECT_EQ(m.scales[1].scale, 0.1);
    EXPECT_GE(m.scales[0].max, m.scales[0].p99);
    const fs::path out = o.output_dir;
    EXPECT_TRUE(fs::exists(out / (m.name + ".json")));
    EXPECT_TRUE(fs::exists(out / ".asperity-batch" / m.name));
    const MeshWithFields ply = read_mesh_with_fields((out / (m.name + ".ply")).string());
    EXPECT_EQ(ply.mesh.V.rows(), m.vertices);
    std::set<std::string> names;
    for (const VertexField& f : ply.fields) names.insert(f.name);
    EXPECT_TRUE(names.count("roughness_0.05") && names.count("roughness_0.1") &&
                names.count("quality"));
  }
  const auto csv = lines(slurp(r.summary_csv));
  ASSERT_EQ(csv.size(), 3u);
  EXPECT_EQ(csv[0],
            "mesh,input,status,vertices,faces,roughness_0.05_max,roughness_0.05_mean,"
            "roughness_0.05_p99,roughness_0.1_max,roughness_0.1_mean,roughness_0.1_p99,seconds,"
            "error");
  EXPECT_EQ(csv[1].rfind("\"sphere\",\"" + inputs[0] + "\",ok,", 0), 0u) << csv[1];
  EXPECT_EQ(lines(slurp(fs::path(o.output_dir) / "summary.jsonl")).size(), 2u);
  // Every file left is an output: the temporary ones are gone.
  for (const auto& e : fs::directory_iterator(o.output_dir))
    EXPECT_EQ(e.path().filename().string().find(".asperity-" + std::to_string(::getpid())),
              std::string::npos)
        << e.path();
}

// summary.csv and summary.jsonl are one transaction (issue 21: on a full disk summary.csv
// could be replaced while summary.jsonl failed): when summary.jsonl cannot be written (here a
// non-empty folder stands in its place), the run fails and the old summary.csv is kept.
TEST_F(Batch, SummariesAreReplacedTogetherOrNotAtAll) {
  const ex::BatchOptions o = options("out");
  fs::create_directories(fs::path(o.output_dir) / "summary.jsonl" / "x");
  std::ofstream(fs::path(o.output_dir) / "summary.csv") << "old summary\n";
  EXPECT_ANY_THROW(ex::run_batch({input("sphere.off")}, o));
  EXPECT_EQ(slurp(fs::path(o.output_dir) / "summary.csv"), "old summary\n");
  for (const auto& e : fs::directory_iterator(o.output_dir))
    EXPECT_EQ(e.path().filename().string().find(".summary"), std::string::npos) << e.path();
}

TEST_F(Batch, FailingMeshIsRecordedAndTheOthersGoOn) {
  const std::vector<std::string> inputs = {input("broken.off"), input("sphere.off"),
                                           input("missing.off")};
  const ex::BatchResult r = ex::run_batch(inputs, options("out", 2));
  ASSERT_EQ(r.meshes.size(), 3u);
  EXPECT_EQ(r.failed(), 2);
  EXPECT_EQ(r.meshes[0].status, ex::BatchStatus::Failed);
  EXPECT_FALSE(r.meshes[0].error.empty());
  EXPECT_EQ(r.meshes[1].status, ex::BatchStatus::Ok) << r.meshes[1].error;
  EXPECT_EQ(r.meshes[2].status, ex::BatchStatus::Failed);
  EXPECT_NE(r.meshes[2].error.find("missing.off"), std::string::npos) << r.meshes[2].error;
  const auto csv = lines(slurp(r.summary_csv));
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_NE(csv[1].find(",failed,"), std::string::npos);
  EXPECT_NE(csv[2].find(",ok,"), std::string::npos);
  const auto jsonl = lines(slurp(fs::path(options("out").output_dir) / "summary.jsonl"));
  ASSERT_EQ(jsonl.size(), 3u);
  EXPECT_NE(jsonl[0].find("\"status\": \"failed\", \"error\": "), std::string::npos);
  EXPECT_FALSE(fs::exists(fs::path(options("out").output_dir) / "broken.ply"));
  EXPECT_FALSE(fs::exists(fs::path(options("out").output_dir) / ".asperity-batch" / "broken"));
}

TEST_F(Batch, ResumeSkipsWhatIsDoneAndRedoesAMissingRecord) {
  const std::vector<std::string> inputs = {input("sphere.off"), input("ok.ply"), input("cube.obj")};
  const ex::BatchOptions o = options("out");
  const ex::BatchResult first = ex::run_batch(inputs, o);
  ASSERT_EQ(first.failed(), 0);
  const std::string ply = slurp(fs::path(o.output_dir) / "cube.ply");
  fs::remove(fs::path(o.output_dir) / ".asperity-batch" / "cube");
  const ex::BatchResult second = ex::run_batch(inputs, o);
  ASSERT_EQ(second.meshes.size(), 3u);
  EXPECT_EQ(second.meshes[0].status, ex::BatchStatus::Skipped);
  EXPECT_EQ(second.meshes[1].status, ex::BatchStatus::Skipped);
  EXPECT_EQ(second.meshes[2].status, ex::BatchStatus::Ok);
  EXPECT_EQ(slurp(fs::path(o.output_dir) / "cube.ply"), ply);
  // A skipped mesh reports what its record holds.
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(second.meshes[i].vertices, first.meshes[i].vertices);
    EXPECT_EQ(second.meshes[i].faces, first.meshes[i].faces);
    ASSERT_EQ(second.meshes[i].scales.size(), 1u);
    // The record holds 9 significant digits.
    const ex::BatchScale &a = second.meshes[i].scales[0], &b = first.meshes[i].scales[0];
    EXPECT_NEAR(a.max, b.max, 1e-8 * b.max);
    EXPECT_NEAR(a.mean, b.mean, 1e-8 * b.mean);
    EXPECT_NEAR(a.p99, b.p99, 1e-8 * b.p99);
  }
  const auto csv = lines(slurp(second.summary_csv));
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv[2].rfind("\"ok\",\"" + inputs[1] + "\",skipped,", 0), 0u) << csv[2];
  EXPECT_EQ(csv[2].substr(csv[2].size() - 2), ",,");  // no seconds for a skipped mesh
  const auto jsonl = lines(slurp(fs::path(o.output_dir) / "summary.jsonl"));
  ASSERT_EQ(jsonl.size(), 3u);
  EXPECT_EQ(jsonl[1].rfind("{\"mesh\": \"ok\", ", 0), 0u) << jsonl[1];
  EXPECT_NE(jsonl[1].find("\"status\": \"skipped\""), std::string::npos) << jsonl[1];
  EXPECT_NE(jsonl[1].find("\"seconds\": null}"), std::string::npos) << jsonl[1];
  // Other options: nothing is skipped.
  ex::BatchOptions other = o;
  other.roughness.smoothing.iterations = 2;
  for (const ex::BatchMesh& m : ex::run_batch(inputs, other).meshes)
    EXPECT_EQ(m.status, ex::BatchStatus::Ok);
}

TEST_F(Batch, OutputsDoNotDependOnJobs) {
  const std::vector<std::string> inputs = {input("sphere.off"), input("cube.obj"), input("ok.ply"),
                                           input("broken.off")};
  const ex::BatchResult one = ex::run_batch(inputs, options("one", 1));
  const ex::BatchResult two = ex::run_batch(inputs, options("two", 2));
  for (const char* name : {"sphere.ply", "cube.ply", "ok.ply"})
    EXPECT_EQ(slurp(dir_ / "one" / name), slurp(dir_ / "two" / name)) << name;
  const auto a = lines(slurp(one.summary_csv)), b = lines(slurp(two.summary_csv));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(without_seconds(a[i]), without_seconds(b[i]));
  EXPECT_EQ(a[4], b[4]);  // the failed row has no seconds
}

TEST_F(Batch, RefusesInvalidOptions) {
  const std::vector<std::string> inputs = {input("sphere.off")};
  ex::BatchOptions o = options("out");
  EXPECT_THROW(ex::run_batch({}, o), InvalidInput);
  o.scales = {0.05, 0.05};
  EXPECT_THROW(ex::run_batch(inputs, o), InvalidInput);
  o.scales = {0.3};
  EXPECT_THROW(ex::run_batch(inputs, o), InvalidInput);
  o = options("out", 0);
  EXPECT_THROW(ex::run_batch(inputs, o), InvalidInput);
  o = options("out");
  o.roughness.auto_scale = true;
  EXPECT_THROW(ex::run_batch(inputs, o), InvalidInput);
  EXPECT_FALSE(fs::exists(o.output_dir));
}

}  // namespace
}  // namespace asperity
