// The batch engine (runs/batch.h) in-process on tiny procedural meshes: complete
// outputs, a failing mesh recorded while the others go on, resumption (skipping what is
// done, redoing a mesh whose record is missing), and outputs that do not depend on --jobs.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/hash.h"
#include "asperity/io/mesh_io.h"
#include "asperity/roughness/option_fields.h"
#include "asperity/roughness/roughness.h"
#include "asperity/runs/batch.h"
#include "asperity/runs/roughness_maps.h"
#include "flat_json.h"
#include "plain_stats.h"
#include "shapes.h"

namespace asperity {
namespace {
namespace fs = std::filesystem;
namespace ex = asperity::runs;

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
    const fs::path out = o.output_dir;
    EXPECT_TRUE(fs::exists(out / (m.name + ".json")));
    EXPECT_TRUE(fs::exists(out / ".asperity-batch" / m.name));
    const MeshWithFields ply = read_mesh_with_fields((out / (m.name + ".ply")).string());
    EXPECT_EQ(ply.mesh.V.rows(), m.vertices);
    // Each scale's map is compute_roughness() of the input at that scale (the PLY holds it
    // as float), and the summaries are its max, mean and p99, recomputed here.
    const TriMesh input = read_mesh(m.input);
    for (size_t k = 0; k < 2; ++k) {
      RoughnessOptions ro = o.roughness;
      ro.scale = o.scales[k];
      const Eigen::VectorXd R = compute_roughness(input, ro).roughness;
      const std::vector<double> values(R.data(), R.data() + R.size());
      const ex::BatchScale& s = m.scales[k];
      EXPECT_EQ(s.scale, o.scales[k]);
      EXPECT_NEAR(s.max, R.maxCoeff(), 1e-12 * R.maxCoeff()) << m.name << " " << k;
      EXPECT_NEAR(s.mean, R.mean(), 1e-12 * R.mean()) << m.name << " " << k;
      EXPECT_NEAR(s.p99, test_support::plain_percentile(values, 99), 1e-12 * R.maxCoeff())
          << m.name << " " << k;
      if (m.name == "cube") {  // not a constant map (the coarse sphere's is 0 everywhere)
        EXPECT_GT(s.max, s.mean) << k;
      }
      std::vector<std::string> names = {k == 0 ? "roughness_0.05" : "roughness_0.1"};
      if (k == 0) names.push_back("quality");  // the first scale's map
      for (const std::string& name : names) {
        const std::vector<double>& stored = test_support::field_values(ply, name);
        ASSERT_EQ(stored.size(), values.size()) << name;
        for (size_t v = 0; v < values.size(); ++v)
          ASSERT_EQ(stored[v], static_cast<double>(static_cast<float>(values[v])))
              << m.name << " " << name << " " << v;
      }
    }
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
  const test_support::FlatJson failed(jsonl[0]);
  EXPECT_EQ(failed.text("status"), "failed");
  EXPECT_EQ(failed.text("error"), r.meshes[0].error);
  EXPECT_EQ(test_support::FlatJson(jsonl[1]).text("status"), "ok");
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
  EXPECT_EQ(jsonl[1].rfind("{\"name\": \"ok\", ", 0), 0u) << jsonl[1];
  const test_support::FlatJson skipped(jsonl[1]);
  EXPECT_EQ(skipped.text("status"), "skipped") << jsonl[1];
  EXPECT_EQ(skipped.text("seconds"), "null") << jsonl[1];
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

// Every option that can change a map, each changed to another valid value found from the
// field table itself (no list typed here, so a new option is tested without a line of this
// file): a flag flipped, an integer one up (or down), a real times 0.8 (or 1.25), a choice the
// next name (or the previous), whichever validate() accepts. auto_scale is left out:
// run_batch refuses it (tested above).
std::vector<std::pair<std::string, RoughnessOptions>> changed_options(
    const RoughnessOptions& base) {
  std::vector<std::pair<std::string, RoughnessOptions>> out;
  for (const Field<RoughnessOptions>& f : fields_of<RoughnessOptions>()) {
    const std::string target(f.json_key());
    if (target == "auto_scale") continue;
    bool found = false;
    for (int attempt = 0; attempt < 2 && !found; ++attempt) {
      RoughnessOptions o = base;
      const double x = f.number(o);
      std::string text;
      if (f.type == FieldType::Flag) {
        text = x != 0 ? "false" : "true";
      } else if (f.type == FieldType::Integer) {
        text = std::to_string(static_cast<long long>(x) + (attempt == 0 ? 1 : -1));
      } else if (f.type == FieldType::Real) {
        text = detail::exact_number(x * (attempt == 0 ? 0.8 : 1.25));
      } else {
        const std::vector<std::string> names = split_list(f.choices(), ',');
        const std::string now = f.show(o);
        size_t k = 0;
        while (k < names.size() && names[k] != now && names[k] != " " + now) ++k;
        std::string next = names[(k + (attempt == 0 ? 1 : names.size() - 1)) % names.size()];
        text = next.substr(next.find_first_not_of(' '));
      }
      try {
        f.set(o, text, target);
        validate(o);
        out.emplace_back(target, o);
        found = true;
      } catch (const InvalidInput&) {
      }
    }
    EXPECT_TRUE(found) << target << ": no other valid value found";
  }
  return out;
}

// The options as text, from the members themselves (written here, not from the table, so
// that a field whose setter changes nothing, or the wrong member, is caught).
std::string describe(const RoughnessOptions& o) {
  std::ostringstream s;
  s.precision(17);
  const SmoothingOptions& m = o.smoothing;
  s << o.scale << ';' << o.auto_scale << ';' << static_cast<int>(o.radius_rule) << ';'
    << o.curvature_radius << ';' << static_cast<int>(m.variant) << ';' << m.iterations << ';'
    << m.lambda << ';' << m.mu << ';' << m.influence << ';' << m.fix_boundary << ';'
    << o.shared_windows << ';' << static_cast<int>(o.path) << ';' << o.proxy.edge << ';'
    << o.proxy.min_reduction << ';' << o.proxy.detail << ';' << o.proxy.centroids;
  return s.str();
}

TEST_F(Batch, ResumeRecomputesWhenAnyOptionChanges) {
  const std::vector<std::string> inputs = {input("cube.obj")};
  const ex::BatchOptions base = options("out");
  const auto changes = changed_options(base.roughness);
  ASSERT_EQ(changes.size() + 1, fields_of<RoughnessOptions>().size());  // all but auto_scale
  ASSERT_EQ(ex::run_batch(inputs, base).meshes[0].status, ex::BatchStatus::Ok);
  ASSERT_EQ(ex::run_batch(inputs, base).meshes[0].status, ex::BatchStatus::Skipped);
  for (const auto& [name, changed] : changes) {
    ex::BatchOptions o = base;
    o.roughness = changed;
    ASSERT_NE(describe(o.roughness), describe(base.roughness)) << name;
    const ex::BatchMesh mesh = ex::run_batch(inputs, o).meshes[0];
    EXPECT_EQ(mesh.status, ex::BatchStatus::Ok) << name << ": " << mesh.error;
    EXPECT_EQ(ex::run_batch(inputs, o).meshes[0].status, ex::BatchStatus::Skipped) << name;
    // Back to the base options: their record was replaced, so this is computed again.
    EXPECT_EQ(ex::run_batch(inputs, base).meshes[0].status, ex::BatchStatus::Ok) << name;
  }
  // The scales and their order.
  ex::BatchOptions two = base;
  two.scales = {0.05, 0.08};
  EXPECT_EQ(ex::run_batch(inputs, two).meshes[0].status, ex::BatchStatus::Ok);
  two.scales = {0.08, 0.05};
  EXPECT_EQ(ex::run_batch(inputs, two).meshes[0].status, ex::BatchStatus::Ok);
  EXPECT_EQ(ex::run_batch(inputs, two).meshes[0].status, ex::BatchStatus::Skipped);
}

TEST_F(Batch, ResumeRecomputesWhenTheInputChanges) {
  const std::vector<std::string> inputs = {input("sphere.off")};
  const ex::BatchOptions o = options("out");
  const ex::BatchMesh first = ex::run_batch(inputs, o).meshes[0];
  ASSERT_EQ(first.status, ex::BatchStatus::Ok) << first.error;
  // Same name, same size class, other content: a finer sphere.
  write_mesh(input("sphere.off"), shapes::geodesic_sphere(2));
  const ex::BatchMesh second = ex::run_batch(inputs, o).meshes[0];
  EXPECT_EQ(second.status, ex::BatchStatus::Ok);
  EXPECT_NE(second.vertices, first.vertices);
  EXPECT_EQ(read_mesh((fs::path(o.output_dir) / "sphere.ply").string()).V.rows(), second.vertices);
  // One byte changed, same size (a digit of a coordinate): computed again.
  std::string text = slurp(input("sphere.off"));
  const size_t digit = text.find_first_of("123456789", text.find('\n', text.find('\n') + 1));
  text[digit] = text[digit] == '1' ? '2' : '1';
  std::ofstream(input("sphere.off"), std::ios::binary) << text;
  EXPECT_EQ(ex::run_batch(inputs, o).meshes[0].status, ex::BatchStatus::Ok);
  // Unchanged bytes, rewritten (a new modification time): skipped.
  std::ofstream(input("sphere.off"), std::ios::binary) << text;
  EXPECT_EQ(ex::run_batch(inputs, o).meshes[0].status, ex::BatchStatus::Skipped);
  // The same bytes under another path with the same NAME: computed (the record's input).
  fs::create_directories(dir_ / "in" / "other");
  fs::copy_file(input("sphere.off"), dir_ / "in" / "other" / "sphere.off");
  const ex::BatchMesh moved =
      ex::run_batch({(dir_ / "in" / "other" / "sphere.off").string()}, o).meshes[0];
  EXPECT_EQ(moved.status, ex::BatchStatus::Ok);
  EXPECT_NE(slurp(fs::path(o.output_dir) / "summary.csv").find("other"), std::string::npos);
}

TEST_F(Batch, ARecordCutShortIsRedoneAndTheSummariesAreWritten) {
  const std::vector<std::string> inputs = {input("sphere.off"), input("cube.obj")};
  const ex::BatchOptions o = options("out");
  ASSERT_EQ(ex::run_batch(inputs, o).failed(), 0);
  const fs::path record = fs::path(o.output_dir) / ".asperity-batch" / "cube";
  const std::string full = slurp(record);
  for (const size_t keep : {full.size() - 1, full.rfind('\n', full.size() - 2) + 12}) {
    std::ofstream(record, std::ios::binary) << full.substr(0, keep);  // a kill mid-write
    fs::remove(fs::path(o.output_dir) / "summary.csv");
    ex::BatchResult r;
    ASSERT_NO_THROW(r = ex::run_batch(inputs, o)) << keep;
    EXPECT_EQ(r.meshes[0].status, ex::BatchStatus::Skipped);
    EXPECT_EQ(r.meshes[1].status, ex::BatchStatus::Ok) << r.meshes[1].error;
    const auto csv = lines(slurp(r.summary_csv));
    ASSERT_EQ(csv.size(), 3u);
    EXPECT_NE(csv[2].find(",ok,"), std::string::npos) << csv[2];
    EXPECT_EQ(slurp(record), full);  // made again, whole
  }
}

TEST_F(Batch, OneMeshStepsGiveTheBatchsOutputs) {
  const std::vector<std::string> inputs = {input("sphere.off"), input("broken.off"),
                                           input("cube.obj")};
  ex::BatchOptions whole = options("whole");
  whole.scales = {0.05, 0.1};
  ex::BatchOptions steps = whole;
  steps.output_dir = (dir_ / "steps").string();
  steps.threads = 2;
  ex::run_batch(inputs, whole);
  const std::vector<std::string> names = ex::mesh_names(inputs);
  std::vector<ex::BatchMesh> meshes;
  for (size_t i = inputs.size(); i-- > 0;)  // in another order, as workers may
    meshes.insert(meshes.begin(), ex::run_batch_mesh(inputs[i], names[i], steps));
  EXPECT_EQ(meshes[1].status, ex::BatchStatus::Failed);
  ex::write_batch_summaries(steps, meshes);
  for (const char* name : {"sphere.ply", "cube.ply", ".asperity-batch/sphere"})
    EXPECT_EQ(slurp(dir_ / "steps" / name), slurp(dir_ / "whole" / name)) << name;
  const auto a = lines(slurp(dir_ / "whole" / "summary.csv"));
  const auto b = lines(slurp(dir_ / "steps" / "summary.csv"));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(without_seconds(a[i]), without_seconds(b[i]));
  // A second round of steps skips what is done, and says so in the summaries.
  const ex::BatchMesh again = ex::run_batch_mesh(inputs[0], names[0], steps);
  EXPECT_EQ(again.status, ex::BatchStatus::Skipped);
  ex::write_batch_summaries(steps, {again});
  EXPECT_NE(slurp(dir_ / "steps" / "summary.csv").find(",skipped,"), std::string::npos);
}

TEST(Fnv1a64, KnownValuesAndStreaming) {
  // The published FNV-1a 64-bit test vectors.
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(fnv1a64("bar", fnv1a64("foo")), fnv1a64("foobar"));
}

}  // namespace
}  // namespace asperity
