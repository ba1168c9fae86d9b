// Smoke and contract tests of the command-line tool: exit codes, outputs, no partial files.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "asperity/io/mesh_io.h"
#include "asperity/roughness/roughness.h"
#include "cli_runner.h"
#include "flat_json.h"
#include "plain_stats.h"
#include "shapes.h"

namespace asperity {
namespace {
namespace fs = std::filesystem;

using Result = test_support::CliResult;
Result run(const std::string& args) {
  return test_support::run_cli(args);
}
using test_support::FlatJson;
using test_support::slurp;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("asperity_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    TriMesh m = shapes::geodesic_sphere(8, 1.0);
    shapes::jitter(m, 0.01, 1);
    write_mesh(path("sphere.off"), m);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // Files in the work directory other than the inputs written by SetUp or the test.
  size_t file_count() const {
    return static_cast<size_t>(
        std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}));
  }
  fs::path dir_;
};

TEST_F(Cli, HelpAndVersion) {
  for (const char* args : {"--help", "roughness --help", "curvature --help", "info --help"}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 0) << args;
    EXPECT_NE(r.out.find("usage"), std::string::npos) << args;
  }
  EXPECT_EQ(run("--version").code, 0);
  // --help of roughness names every option with its default.
  const Result r = run("roughness --help");
  for (const char* opt : {"--scale", "--curvature-radius", "--radius-rule", "--smoothing",
                          "--iterations", "--fix-boundary", "--all-fields", "--csv", "--vtk",
                          "--json", "--threads", "--quiet", "default 0.01"})
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
}

// Every command's --help lists each option once per section, and the command accepts every
// option its help lists (a flag alone, others with a value): the help and the parser are one
// list (watermark embed and extract: their own section and the common one). A listed option that
// the parser refused would exit 2 with "unknown option".
TEST_F(Cli, HelpListsEachOptionOnceAndEveryListedOptionIsAccepted) {
  for (const char* command :
       {"roughness", "curvature", "info", "compare", "mask-noise", "segment", "watermark embed",
        "watermark extract", "attack", "compress", "decompress", "render", "report", "batch",
        "experiment masking", "experiment simplification", "experiment estimators",
        "experiment watermark", "experiment compression"}) {
    const Result help = run(std::string(command) + " --help");
    ASSERT_EQ(help.code, 0) << command;
    std::istringstream lines(help.out);
    std::vector<std::string> section;
    bool other = false;  // watermark's help has the sections of embed and extract
    int listed = 0;
    for (std::string line; std::getline(lines, line);) {
      if (!line.empty() && line.back() == ':') {  // "embed options:" ...
        section.clear();
        const std::string sub = line.substr(0, line.find(' '));
        other = (sub == "embed" || sub == "extract") &&
                std::string(command).find(sub) == std::string::npos;
      }
      if (line.rfind("  -", 0) != 0 || other) continue;
      std::istringstream words(line);
      std::string name;
      words >> name;
      if (name == "-o,") words >> name;  // "-o, --output FILE"
      EXPECT_EQ(std::count(section.begin(), section.end(), name), 0) << command << " " << name;
      section.push_back(name);
      ++listed;
      // Accepted: the parser fails later (a missing input, a bad value), never on the name.
      const Result r = run(std::string(command) + " " + name + " 1");
      EXPECT_EQ(r.out.find("unknown option"), std::string::npos) << command << " " << name;
    }
    EXPECT_GT(listed, 0) << command;
  }
}

TEST_F(Cli, BadUsageExitsTwoWithOneLine) {
  const std::string in = path("sphere.off"), out = path("o.ply");
  for (const std::string& args : std::vector<std::string>{
           "", "frobnicate", "roughness", "roughness " + in,
           "roughness " + in + " -o " + out + " --scale 0",
           "roughness " + in + " -o " + out + " --scale nan",
           "roughness " + in + " -o " + out + " --bogus",
           "roughness " + in + " -o " + out + " --iterations 2.5",
           "roughness " + in + " -o " + out + " --smoothing magic",
           "roughness " + in + " -o " + path("o.txt"), "roughness " + in + " -o " + in,
           "roughness " + in + " -o " + path("missing/o.ply"),
           "roughness " + in + " -o " + out + " --vtk " + path("missing/o.vtk"),
           "curvature " + in + " -o " + out + " --vtk " + in,
           "curvature " + in + " -o " + out + " --radius -1", "info"}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    if (!args.empty()) {
      EXPECT_NE(r.out.find("error"), std::string::npos) << args;
      EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << "\n" << r.out;
    }
  }
  EXPECT_EQ(file_count(), 1u) << "a failed run left a file behind";
}

// The three outputs hold the map of compute_roughness() on the same file: the PLY's fields
// to float precision, the CSV's to its 9 significant digits (and each row's R is the
// asymmetric difference of its kav and kav_smoothed), and the JSON's summary is that of the
// map, recomputed here.
TEST_F(Cli, RoughnessWritesPlyCsvJson) {
  const Result r =
      run("roughness " + path("sphere.off") + " -o " + path("r.ply") + " --scale 0.1" + " --csv " +
          path("r.csv") + " --json " + path("r.json") + " --all-fields --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.out.empty()) << "--quiet printed: " << r.out;
  const TriMesh input = read_mesh(path("sphere.off"));
  RoughnessOptions o;
  o.scale = 0.1;
  const Roughness want = compute_roughness(input, o);
  const std::vector<double> R(want.roughness.data(), want.roughness.data() + want.roughness.size());

  const MeshWithFields ply = read_mesh_with_fields(path("r.ply"));
  EXPECT_EQ(ply.mesh.V.rows(), 642);
  EXPECT_EQ(ply.mesh.F.rows(), 1280);
  for (const auto& [name, field] :
       {std::pair{"roughness", &want.roughness}, std::pair{"quality", &want.roughness},
        std::pair{"kmax", &want.k_max}, std::pair{"kav", &want.kav},
        std::pair{"kav_smoothed", &want.kav_smoothed}}) {
    const std::vector<double>& stored = test_support::field_values(ply, name);
    ASSERT_EQ(static_cast<Eigen::Index>(stored.size()), field->size()) << name;
    for (Eigen::Index v = 0; v < field->size(); ++v)
      ASSERT_EQ(stored[v], static_cast<double>(static_cast<float>((*field)[v])))
          << name << " " << v;
  }
  EXPECT_NE(slurp(path("r.ply")).find("property uint8 red"), std::string::npos);

  const std::string csv = slurp(path("r.csv"));
  EXPECT_EQ(csv.rfind("vertex,roughness,kmax,kav,kav_smoothed\n", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 643);
  std::istringstream rows(csv.substr(csv.find('\n') + 1));
  const double digits = 1e-8 * want.kav.cwiseAbs().maxCoeff();  // 9 significant digits
  int64_t count = 0;
  for (std::string row; std::getline(rows, row); ++count) {
    std::istringstream cells(row);
    double x[5];
    char comma = 0;
    cells >> x[0];
    for (int k = 1; k < 5; ++k) cells >> comma >> x[k];
    ASSERT_TRUE(cells) << row;
    const auto v = static_cast<Eigen::Index>(x[0]);
    ASSERT_EQ(v, count);
    EXPECT_NEAR(x[1], std::max(0.0, x[3] - x[4]), 2 * digits) << row;
    EXPECT_NEAR(x[1], want.roughness[v], digits) << row;
    EXPECT_NEAR(x[2], want.k_max[v], 1e-8 * want.k_max[v]) << row;
  }
  EXPECT_EQ(count, 642);

  const FlatJson j(slurp(path("r.json")));
  // The run record (docs/run-record.md).
  EXPECT_EQ(j.text("input/path"), path("sphere.off"));
  EXPECT_EQ(j.number("input/bytes"), static_cast<double>(fs::file_size(path("sphere.off"))));
  EXPECT_EQ(j.number("mesh/vertices"), 642);
  EXPECT_EQ(j.number("mesh/faces"), 1280);
  const double L = bounding_box(input).max_side();
  EXPECT_NEAR(j.number("mesh/bbox_side"), L, 1e-8 * L);
  EXPECT_EQ(j.number("parameters/scale"), 0.1);
  EXPECT_EQ(j.number("maps/roughness/scale"), 0.1);
  EXPECT_NEAR(j.number("maps/roughness/scale_absolute"), 0.1 * L, 1e-8 * L);
  EXPECT_NEAR(j.number("maps/roughness/curvature_radius"), 0.05, 1e-12);
  const double zeros = static_cast<double>(std::count(R.begin(), R.end(), 0.0));
  double mean = 0;
  for (const double x : R) mean += x / static_cast<double>(R.size());
  for (const auto& [key, value] :
       {std::pair{"min", *std::min_element(R.begin(), R.end())},
        std::pair{"max", *std::max_element(R.begin(), R.end())}, std::pair{"mean", mean},
        std::pair{"median", test_support::plain_percentile(R, 50)},
        std::pair{"p90", test_support::plain_percentile(R, 90)},
        std::pair{"p99", test_support::plain_percentile(R, 99)},
        std::pair{"zero_fraction", zeros / static_cast<double>(R.size())}})
    EXPECT_NEAR(j.number(std::string("maps/roughness/summary/") + key), value,
                1e-8 * std::abs(value) + 1e-15)
        << key;
  // a map, not a constant
  EXPECT_GT(j.number("maps/roughness/summary/max"), j.number("maps/roughness/summary/p99"));
  EXPECT_NEAR(j.number("maps/roughness/smoothing/max_displacement"), want.max_displacement,
              1e-8 * want.max_displacement);
  EXPECT_EQ(j.number("maps/roughness/smoothing/flipped_faces_fraction"),
            want.flipped_faces_fraction);
  for (const char* stage : {"curvature", "windows", "total"})
    EXPECT_GE(j.number(std::string("maps/roughness/timings_s/") + stage), 0) << stage;
  EXPECT_GE(j.number("timings_s/read"), 0);
  EXPECT_GE(j.number("timings_s/total"), j.number("maps/roughness/timings_s/curvature"));
  EXPECT_GE(j.number("threads"), 1);
  EXPECT_GT(j.number("peak_rss_bytes"), 1e6);
  EXPECT_FALSE(j.text("version").empty());
  EXPECT_EQ(slurp(path("r.json")).find("nan"), std::string::npos);
  EXPECT_EQ(file_count(), 4u) << "temporary files left behind";
}

// --scale E1,E2: one map per scale in one PLY/CSV/JSON, each equal to the single-scale run's.
TEST_F(Cli, RoughnessAtSeveralScalesEqualsSingleRuns) {
  const Result r =
      run("roughness " + path("sphere.off") + " -o " + path("m.ply") + " --scale 0.1,0.2 --csv " +
          path("m.csv") + " --json " + path("m.json") + " --all-fields --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const MeshWithFields several = read_mesh_with_fields(path("m.ply"));
  int maps = 0;
  for (const VertexField& f : several.fields) {  // every map names its unit in the header
    if (f.name != "red" && f.name != "green" && f.name != "blue") {
      EXPECT_EQ(f.unit, "1/L") << f.name;
      ++maps;
    }
  }
  EXPECT_EQ(maps, 11);  // roughness, kmax, kav, kmax_smoothed, kav_smoothed at 2 scales; quality
  int curvatures = 0;
  ASSERT_EQ(run("curvature " + path("sphere.off") + " -o " + path("k.ply") + " --quiet").code, 0);
  for (const VertexField& f : read_mesh_with_fields(path("k.ply")).fields) {
    if (f.name == "kmax" || f.name == "kmin") {
      EXPECT_EQ(f.unit, "1/input unit") << f.name;
      ++curvatures;
    }
  }
  EXPECT_EQ(curvatures, 2);
  for (const char* scale : {"0.1", "0.2"}) {
    ASSERT_EQ(run("roughness " + path("sphere.off") + " -o " + path("one.ply") + " --scale " +
                  scale + " --all-fields --quiet")
                  .code,
              0);
    const MeshWithFields one = read_mesh_with_fields(path("one.ply"));
    for (const char* field : {"roughness", "kmax", "kav_smoothed"}) {
      const std::vector<double>* a = nullptr;
      const std::vector<double>* b = nullptr;
      for (const VertexField& f : several.fields)
        if (f.name == std::string(field) + "_" + scale) a = &f.values;
      for (const VertexField& f : one.fields)
        if (f.name == field) b = &f.values;
      ASSERT_TRUE(a && b) << field << " at " << scale;
      EXPECT_EQ(*a, *b) << field << " at " << scale;
    }
  }
  EXPECT_EQ(slurp(path("m.csv"))
                .rfind("vertex,roughness_0.1,kmax_0.1,kav_0.1,kav_smoothed_0.1,"
                       "roughness_0.2,",
                       0),
            0u);
  const std::string json = slurp(path("m.json"));
  EXPECT_NE(json.find("\"roughness_0.1\""), std::string::npos);
  EXPECT_NE(json.find("\"roughness_0.2\""), std::string::npos);
  EXPECT_EQ(
      run("roughness " + path("sphere.off") + " -o " + path("x.ply") + " --scale 0.1,0.1").code,
      2);  // the same scale twice
}

// --path: exact by default and said so in the JSON; proxy runs on a mesh much finer than its
// proxy (642 vertices against a proxy of about 60 at eps = 0.25 L, edge 1 eps) and falls back
// to exact, saying so, on one that is not; bad values are usage errors.
TEST_F(Cli, RoughnessPathIsChosenAndReported) {
  const std::string in = path("sphere.off"), json = path("p.json");
  const std::string base = "roughness " + in + " -o " + path("p.ply") + " --json " + json;
  ASSERT_EQ(run(base + " --scale 0.25 --quiet").code, 0);
  EXPECT_EQ(FlatJson(slurp(json)).text("maps/roughness/path"), "exact");
  ASSERT_EQ(run(base + " --scale 0.25 --path proxy --proxy-edge 1 --quiet").code, 0);
  const FlatJson proxy(slurp(json));
  EXPECT_EQ(proxy.text("maps/roughness/path"), "proxy") << slurp(json);
  EXPECT_GT(proxy.number("maps/roughness/proxy_vertices"), 0);
  EXPECT_LT(proxy.number("maps/roughness/proxy_vertices"), 642 / 4);
  EXPECT_TRUE(proxy.has("maps/roughness/timings_s/proxy_transfer"));    // its own stages
  ASSERT_EQ(run(base + " --scale 0.02 --path proxy --quiet").code, 0);  // not fine enough
  const FlatJson fallback(slurp(json));
  EXPECT_EQ(fallback.text("maps/roughness/path"), "exact");
  EXPECT_FALSE(fallback.has("maps/roughness/timings_s/proxy_transfer"));
  EXPECT_EQ(run(base + " --path fast").code, 2);
  EXPECT_EQ(run(base + " --proxy-edge 0.5").code, 2);  // only with --path proxy
  EXPECT_EQ(run(base + " --path proxy --proxy-edge 2").code, 2);
  EXPECT_EQ(run(base + " --method gl --path proxy").code, 2);
}

// --radius-rule: scale (rho = eps/2) by default; --curvature-radius alone means fixed; auto is
// the paper's rule. A mesh whose mean edge (0.075 L here) exceeds 2 eps gets a warning under
// the default rule only.
TEST_F(Cli, RoughnessRadiusRules) {
  const std::string in = path("sphere.off"), out = path("r.ply"), json = path("r.json");
  const auto rough = [&](const std::string& opts) {
    return run("roughness " + in + " -o " + out + " --json " + json + " " + opts);
  };
  Result r = rough("--scale 0.1");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;
  FlatJson j(slurp(json));
  EXPECT_EQ(j.text("parameters/radius_rule"), "scale");
  EXPECT_EQ(j.number("maps/roughness/curvature_radius"), 0.05);
  EXPECT_GT(j.number("maps/roughness/mean_edge"), 0.05);  // 0.075 L (see above)
  EXPECT_LT(j.number("maps/roughness/mean_edge"), 0.1);

  r = rough("--scale 0.1 --curvature-radius 0.03");
  ASSERT_EQ(r.code, 0) << r.out;
  j = FlatJson(slurp(json));
  EXPECT_EQ(j.text("parameters/radius_rule"), "fixed");
  EXPECT_EQ(j.number("maps/roughness/curvature_radius"), 0.03);

  r = rough("--scale 0.02");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("warning: " + in + ": mean edge length"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--radius-rule auto"), std::string::npos) << r.out;
  EXPECT_EQ(rough("--scale 0.02 --quiet").out, "");
  r = rough("--scale 0.02 --radius-rule auto");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;
  EXPECT_EQ(FlatJson(slurp(json)).text("parameters/radius_rule"), "auto");

  for (const char* bad : {"--radius-rule scale --curvature-radius 0.01", "--radius-rule magic"}) {
    r = rough(bad);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("--radius-rule"), std::string::npos) << bad << ": " << r.out;
  }
  EXPECT_EQ(run("curvature " + in + " -o " + out + " --radius-rule scale").code, 2);
}

TEST_F(Cli, RoughnessMethodGl) {
  const Result r =
      run("roughness " + path("sphere.off") + " -o " + path("g.ply") + " --method gl --csv " +
          path("g.csv") + " --json " + path("g.json") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.out.empty()) << "--quiet printed: " << r.out;
  const std::string ply = slurp(path("g.ply"));
  for (const char* prop :
       {"property float scalar_roughness", "property float quality", "property uint8 red"})
    EXPECT_NE(ply.find(prop), std::string::npos) << prop;
  EXPECT_EQ(ply.find("kmax"), std::string::npos);
  const std::string csv = slurp(path("g.csv"));
  EXPECT_EQ(csv.rfind("vertex,roughness\n", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 643);
  const std::string json = slurp(path("g.json"));
  for (const char* key : {"\"method\": \"gl\"", "\"roughness\"", "\"mean\"", "\"timings_s\"",
                          "\"read\"", "\"total\"", "\"vertices\": 642"})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  for (const char* key : {"\"smoothing\"", "\"curvature_radius\"", "\"scale\"", "\"parameters\""})
    EXPECT_EQ(json.find(key), std::string::npos) << key;
  EXPECT_EQ(json.find("nan"), std::string::npos);
  EXPECT_EQ(file_count(), 4u) << "temporary files left behind";
  // The default method is named in the JSON too.
  ASSERT_EQ(run("roughness " + path("sphere.off") + " -o " + path("l.ply") +
                " --scale 0.1 --json " + path("l.json") + " --quiet")
                .code,
            0);
  EXPECT_NE(slurp(path("l.json")).find("\"method\": \"lavoue2009\""), std::string::npos);
  EXPECT_NE(run("roughness --help").out.find("curvature-variance"), std::string::npos);
}

TEST_F(Cli, RoughnessMethodUsageErrors) {
  const std::string in = path("sphere.off"), out = path("o.ply");
  for (const std::string& args :
       std::vector<std::string>{"roughness " + in + " -o " + out + " --method bogus",
                                "roughness " + in + " -o " + out + " --method GL",
                                "roughness " + in + " -o " + out + " --method gl --all-fields",
                                "roughness " + in + " -o " + out + " --method fmpd --scale 0.02"}) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("error"), std::string::npos) << args;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << "\n" << r.out;
  }
  EXPECT_NE(run("roughness " + in + " -o " + out + " --method bogus").out.find("m2"),
            std::string::npos);
  EXPECT_EQ(file_count(), 1u) << "a failed run left a file behind";
}

TEST_F(Cli, CurvatureAndInfo) {
  const Result c = run("curvature " + path("sphere.off") + " -o " + path("c.ply") + " --csv " +
                       path("c.csv") + " --radius-absolute 0.5 --quiet");
  ASSERT_EQ(c.code, 0) << c.out;
  const std::string csv = slurp(path("c.csv"));
  EXPECT_EQ(csv.rfind("vertex,kmin,kmax\n", 0), 0u);
  // A unit sphere: the second row's kmax is close to 1 (inverse input units).
  std::istringstream rows(csv);
  std::string header, row;
  std::getline(rows, header);
  std::getline(rows, row);
  const double kmax = std::stod(row.substr(row.rfind(',') + 1));
  EXPECT_NEAR(kmax, 1.0, 0.15);
  const Result i = run("info " + path("sphere.off"));
  EXPECT_EQ(i.code, 0);
  EXPECT_NE(i.out.find("vertices              642"), std::string::npos) << i.out;
  EXPECT_NE(i.out.find("euler characteristic  2"), std::string::npos) << i.out;
}

// Malformed, truncated and random files: exit code 2 with one line, no output left behind.
// --scale auto: eps from suggest_scale, reported in the JSON with scale_auto; the default's
// below-ring warning names it with its value; info prints h and the same value; passing the
// printed value back gives the same map.
TEST_F(Cli, ScaleAutoReportedAndSuggested) {
  TriMesh coarse = shapes::geodesic_sphere(3, 1.0);
  shapes::jitter(coarse, 0.02, 4);
  write_mesh(path("coarse.off"), coarse);
  const ScaleSuggestion s = suggest_scale(coarse);
  char value[32];
  std::snprintf(value, sizeof value, "%.3g", s.scale);
  ASSERT_GT(s.mean_edge, 0.02);  // the default eps = 0.01 is below one ring here
  EXPECT_GE(s.scale, s.ring_radius);
  EXPECT_EQ(std::stod(value), s.scale);

  Result r = run("roughness " + path("coarse.off") + " -o " + path("d.ply"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("--scale auto (" + std::string(value) + " here)"), std::string::npos)
      << r.out;

  r = run("roughness " + path("coarse.off") + " -o " + path("a.ply") + " --scale auto --csv " +
          path("a.csv") + " --json " + path("a.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string json = slurp(path("a.json"));
  EXPECT_NE(json.find("\"scale\": " + std::string(value)), std::string::npos) << json;
  EXPECT_NE(json.find("\"scale_auto\": true"), std::string::npos) << json;
  r = run("roughness " + path("coarse.off") + " -o " + path("b.ply") + " --scale " + value +
          " --csv " + path("b.csv") + " --json " + path("b.json") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(slurp(path("a.csv")), slurp(path("b.csv")));
  EXPECT_NE(slurp(path("b.json")).find("\"scale_auto\": false"), std::string::npos);

  r = run("info " + path("coarse.off") + " --json " + path("i.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("mean edge length h"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("suggested scale       " + std::string(value)), std::string::npos) << r.out;
  EXPECT_NE(slurp(path("i.json")).find("\"suggested_scale\": " + std::string(value)),
            std::string::npos);
  EXPECT_EQ(run("roughness " + path("coarse.off") + " -o " + path("c.ply") + " --scale autox").code,
            2);
}

// Issue 12 §3 through the CLI: exit 2 with one line and no output for a count the file cannot
// hold, an overflowing bounding box, a watermark of a sphere at 1e308, a stream beyond
// --max-vertices; a coordinate beyond the float range comes back exactly from the PLY.
TEST_F(Cli, ExtremeInputsExitTwoOrKeepEveryDigit) {
  std::ofstream(path("counts.off")) << "OFF\n3 2305843009213693952 0\n";
  std::ofstream(path("wide.obj")) << "v -1e308 0 0\nv 1e308 0 0\nv 0 1 0\nf 1 2 3\n";
  TriMesh huge = shapes::geodesic_sphere(4, 1e308);
  write_mesh(path("huge.off"), huge);
  struct Case {
    std::string args, needle;
  };
  const Case cases[] = {
      {"info " + path("counts.off"), "2305843009213693952"},
      {"roughness " + path("counts.off") + " -o " + path("x.ply"), "bytes"},
      {"roughness " + path("wide.obj") + " -o " + path("x.ply"), "vertex 0"},
      {"watermark embed " + path("huge.off") + " -o " + path("x.off") + " --key 3 --json " +
           path("x.json"),
       "double range"},
  };
  for (const Case& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.needle), std::string::npos) << c.args << ": " << r.out;
    EXPECT_FALSE(fs::exists(path("x.ply")) || fs::exists(path("x.off")) ||
                 fs::exists(path("x.json")))
        << c.args;
  }

  ASSERT_EQ(run("compress " + path("sphere.off") + " -o " + path("s.asp") + " --quiet").code, 0);
  Result r = run("decompress " + path("s.asp") + " -o " + path("s.ply") + " --max-vertices 100");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--max-vertices"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("s.ply")));
  EXPECT_NE(run("decompress --help").out.find("--max-vertices N"), std::string::npos);
  r = run("decompress " + path("s.asp") + " -o " + path("s.ply") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(slurp(path("s.ply")).find("property double x"), std::string::npos);

  // A clean sphere far from L = 1: watermark embed (MSDM2, the RMS) computes in range and
  // writes finite numbers.
  for (const double scale : {1e300, 1e-300}) {
    TriMesh m = shapes::geodesic_sphere(4, scale);
    write_mesh(path("far_sphere.off"), m);
    r = run("watermark embed " + path("far_sphere.off") + " -o " + path("wm.off") +
            " --key 3 --quiet --json " + path("wm.json"));
    ASSERT_EQ(r.code, 0) << scale << ": " << r.out;
    const std::string json = slurp(path("wm.json"));
    for (const char* key : {"\"rms_displacement\": ", "\"msdm2\": "}) {
      const size_t at = json.find(key);
      ASSERT_NE(at, std::string::npos) << key;
      EXPECT_NE(json.compare(at + std::strlen(key), 4, "null"), 0) << scale << ": " << json;
    }
    EXPECT_TRUE(read_mesh(path("wm.off")).V.allFinite()) << scale;
  }

  std::ofstream(path("far.obj")) << "v 3.67 1e150 -1.45\nv 1000000.001 2 3\nv 0 0 1\n"
                                    "v 1 1 1\nf 1 2 3\nf 2 4 3\n";
  r = run("roughness " + path("far.obj") + " -o " + path("far.ply") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(read_mesh(path("far.ply")).V, read_mesh(path("far.obj")).V);
}

TEST_F(Cli, BrokenFilesExitTwo) {
  {
    std::ofstream f(path("garbage.ply"), std::ios::binary);
    std::mt19937 rng(5);
    for (int i = 0; i < 5000; ++i) f.put(static_cast<char>(rng()));
  }
  {
    TriMesh m = shapes::geodesic_sphere(6, 1.0);
    write_mesh(path("full.ply"), m);
    const std::string bytes = slurp(path("full.ply"));
    std::ofstream(path("truncated.ply"), std::ios::binary) << bytes.substr(0, bytes.size() * 2 / 3);
  }
  std::ofstream(path("empty.off")) << "OFF\n0 0 0\n";
  std::ofstream(path("nan.obj")) << "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n";
  std::ofstream(path("range.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
  for (const char* name : {"garbage.ply", "truncated.ply", "empty.off", "nan.obj", "range.obj",
                           "does_not_exist.off"}) {
    const Result r =
        run("roughness " + path(name) + " -o " + path("x.ply") + " --json " + path("x.json"));
    EXPECT_EQ(r.code, 2) << name << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << name << ": " << r.out;
    EXPECT_FALSE(fs::exists(path("x.ply")) || fs::exists(path("x.json"))) << name;
  }
}

// Runs `cmd` (its stderr into its stdout) on the FIFO `fifo`, writing `mesh` into it once the
// command has it open for reading (`opened` runs then, before the write). Returns the exit
// status (pclose) and the output; `was_opened` says whether the command opened its input.
int run_on_fifo(const std::string& cmd, const std::string& fifo, const std::string& mesh,
                const std::function<void()>& opened, std::string& out, bool& was_opened) {
  const auto old_sigpipe = std::signal(SIGPIPE, SIG_IGN);  // if the command dies early
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  // Without O_NONBLOCK this open would wait forever if the command never read its input;
  // with it, it fails (ENXIO) until the command has the FIFO open for reading.
  int fd = -1;
  for (int i = 0; i < 6000 && fd < 0; ++i) {
    fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  was_opened = fd >= 0;
  if (fd >= 0) {
    opened();
    ::fcntl(fd, F_SETFL, 0);
    for (size_t done = 0; done < mesh.size();) {
      const ssize_t n = ::write(fd, mesh.data() + done, mesh.size() - done);
      if (n <= 0) break;
      done += static_cast<size_t>(n);
    }
    ::close(fd);
  }
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  std::signal(SIGPIPE, old_sigpipe);
  return status;
}

// A failure when the outputs are moved into place (Outputs::commit) is an I/O error: exit 2,
// one line, and nothing left behind (no CSV, no temporary). To make the final rename fail,
// the output path becomes a directory after the command has checked it: the input is a FIFO,
// outputs are registered before the input is read, so once the command has opened the FIFO
// the test creates the directory and only then feeds the mesh.
TEST_F(Cli, CommitFailureExitsTwoAndLeavesNothing) {
  const std::string fifo = path("fifo.off");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string mesh = slurp(path("sphere.off"));
  const std::string cmd = std::string(ASPERITY_CLI) + " roughness " + fifo + " -o " +
                          path("out.ply") + " --csv " + path("out.csv") + " --quiet 2>&1";
  std::string out;
  bool opened = false;
  const int status = run_on_fifo(
      cmd, fifo, mesh,
      [&] {
        fs::create_directory(path("out.ply"));
        std::ofstream(path("out.ply/keep")) << "not an output\n";
      },
      out, opened);
  ASSERT_TRUE(opened) << "the command never opened its input: " << out;
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 2) << out;
  EXPECT_NE(out.find("cannot replace '" + path("out.ply") + "'"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_FALSE(fs::exists(path("out.csv")));
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"fifo.off", "out.ply", "sphere.off"}));
  EXPECT_EQ(std::distance(fs::directory_iterator(path("out.ply")), fs::directory_iterator{}), 1);
}

// A FIFO input with --json: the run record names it by its path alone. Hashing it for the
// record opened it a second time, which waits for a writer that never comes (the run hung).
TEST_F(Cli, FifoInputWithJsonNamesThePathOnly) {
  const std::string fifo = path("pipe.off");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string mesh = slurp(path("sphere.off"));
  const std::string cmd = std::string(ASPERITY_CLI) + " roughness " + fifo + " -o " +
                          path("p.ply") + " --json " + path("p.json") + " --quiet 2>&1";
  std::string out;
  bool opened = false;
  const int status = run_on_fifo(
      cmd, fifo, mesh, [] {}, out, opened);
  ASSERT_TRUE(opened) << out;
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  const FlatJson j(slurp(path("p.json")));
  EXPECT_EQ(j.text("input/path"), fifo);
  EXPECT_FALSE(j.has("input/bytes"));
  EXPECT_FALSE(j.has("input/fnv1a64"));
  EXPECT_EQ(j.number("mesh/vertices"), 642);
}

// SIGTERM while a command holds its outputs' temporaries (issue 21: they were left behind,
// and no later run removed them). The outputs are registered, their temporaries created,
// before the input is read; the input is a FIFO whose writer never sends, so the command is
// surely in the middle of its run when the signal comes. It dies by the signal and leaves
// only what was there.
TEST_F(Cli, SigtermLeavesNoTemporaries) {
  const std::string fifo = path("slow.off");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  fs::create_directory(path("sig"));
  std::ofstream(path("sig/out.csv")) << "old\n";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::signal(SIGTERM, SIG_DFL);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(ASPERITY_CLI, "asperity", "roughness", fifo.c_str(), "-o", path("sig/out.ply").c_str(),
            "--csv", path("sig/out.csv").c_str(), "--json", path("sig/out.json").c_str(), nullptr);
    ::_exit(127);
  }
  auto count = [&] {
    return std::distance(fs::directory_iterator(path("sig")), fs::directory_iterator{});
  };
  for (int i = 0; i < 6000 && count() < 4; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(count(), 4);  // out.csv and the three temporaries
  ASSERT_EQ(::kill(child, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  EXPECT_EQ(count(), 1);
  EXPECT_EQ(slurp(path("sig/out.csv")), "old\n");
}

// The shared corpus of broken meshes: each gives exit code 2 with one line, or success with
// the documented result (a warning line naming the defect), and never a crash.
TEST_F(Cli, SharedBadFiles) {
  const fs::path bad = fs::path(ASPERITY_SHARED_DIR) / "data" / "bad";
  if (!fs::is_directory(bad)) GTEST_SKIP() << "no " << bad;
  for (const auto& entry : fs::directory_iterator(bad)) {
    const std::string name = entry.path().filename().string();
    const Result r =
        run("roughness " + entry.path().string() + " -o " + path("b.ply") + " --scale 0.05");
    EXPECT_TRUE(r.code == 0 || r.code == 2) << name << ": exit " << r.code << "\n" << r.out;
    if (r.code == 2) {
      EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << name << ": " << r.out;
      EXPECT_FALSE(fs::exists(path("b.ply"))) << name;
    } else {
      const TriMesh out = read_mesh(path("b.ply"));
      EXPECT_GT(out.V.rows(), 0) << name;
      EXPECT_EQ(r.out.find("nan"), std::string::npos) << name;
    }
    fs::remove(path("b.ply"));
  }
}

TEST_F(Cli, CompareIdenticalIsZeroForEveryMetric) {
  for (const char* metric : {"msdm", "msdm2", "rms", "hausdorff"}) {
    const Result r =
        run(std::string("compare ") + path("sphere.off") + " " + path("sphere.off") + " --metric " +
            metric + " --json " + path("c.json") + " --map " + path("c.ply") + " --quiet");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(r.out, std::string(metric) + " 0\n");
    const std::string json = slurp(path("c.json"));
    for (const char* key : {"\"metric\"", "\"value\": 0", "\"reference\"", "\"test\"",
                            "\"parameters\"", "\"timings_s\""})
      EXPECT_NE(json.find(key), std::string::npos) << metric << " " << key;
    EXPECT_NE(slurp(path("c.ply")).find("property float scalar_distortion"), std::string::npos);
  }
}

TEST_F(Cli, CompareMsdm2OptionsAndBadDirection) {
  TriMesh m = read_mesh(path("sphere.off"));
  shapes::jitter(m, 0.01, 5);
  write_mesh(path("noisy2.off"), m);
  const Result r = run("compare " + path("sphere.off") + " " + path("noisy2.off") +
                       " --metric msdm2 --direction test-to-reference --scales 2 --json " +
                       path("m2.json") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("msdm2 ", 0), 0u) << r.out;
  EXPECT_GT(std::stod(r.out.substr(r.out.find(' ') + 1)), 0.0);
  const std::string json = slurp(path("m2.json"));
  for (const char* key : {"\"scales\": 2", "\"direction\": \"test-to-reference\"",
                          "\"test_to_reference\"", "\"reference_to_test\""})
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  const Result bad = run("compare " + path("sphere.off") + " " + path("noisy2.off") +
                         " --metric msdm2 --direction sideways --quiet");
  EXPECT_EQ(bad.code, 2) << bad.out;
  const Result bad_scales = run("compare " + path("sphere.off") + " " + path("noisy2.off") +
                                " --metric msdm2 --scales 0 --quiet");
  EXPECT_EQ(bad_scales.code, 2) << bad_scales.out;
}

TEST_F(Cli, CompareGrowsWithNoiseAndRefusesBadPairs) {
  TriMesh m = read_mesh(path("sphere.off"));
  double previous = 0;
  for (const double a : {0.002, 0.01}) {
    TriMesh noisy = m;
    shapes::jitter(noisy, a, 4);
    write_mesh(path("noisy.off"), noisy);
    const Result r =
        run("compare " + path("sphere.off") + " " + path("noisy.off") + " --metric msdm --quiet");
    ASSERT_EQ(r.code, 0) << r.out;
    const double value = std::stod(r.out.substr(r.out.find(' ') + 1));
    EXPECT_GT(value, previous);
    previous = value;
  }
  write_mesh(path("other.off"), shapes::geodesic_sphere(5, 1.0));
  const Result different =
      run("compare " + path("sphere.off") + " " + path("other.off") + " --metric msdm");
  EXPECT_EQ(different.code, 2);
  EXPECT_NE(different.out.find("identical connectivity"), std::string::npos) << different.out;
  EXPECT_EQ(
      run("compare " + path("sphere.off") + " " + path("other.off") + " --metric rms --quiet").code,
      0);
  EXPECT_EQ(run("compare " + path("sphere.off") + " --metric rms").code, 2);
  EXPECT_EQ(run("compare " + path("sphere.off") + " " + path("sphere.off") + " --metric psnr").code,
            2);
  // Two triangles sharing one vertex only: a non-manifold vertex.
  std::ofstream(path("bowtie.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\n"
                                       "f 1 2 3\nf 1 4 5\n";
  const Result nm = run("compare " + path("bowtie.obj") + " " + path("bowtie.obj") +
                        " --metric hausdorff --quiet");
  EXPECT_EQ(nm.code, 2);
  EXPECT_NE(nm.out.find("non-manifold"), std::string::npos) << nm.out;
}

TEST_F(Cli, MaskNoiseHitsRms) {
  const Result r = run("mask-noise " + path("sphere.off") + " -o " + path("n.off") +
                       " --on rough --rms 0.002 --scale 0.1 --json " + path("n.json") + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const TriMesh in = read_mesh(path("sphere.off")), out = read_mesh(path("n.off"));
  ASSERT_EQ(out.V.rows(), in.V.rows());
  EXPECT_EQ(out.F, in.F);
  const double L = bounding_box(in).max_side();
  const double rms = std::sqrt((out.V - in.V).rowwise().squaredNorm().mean()) / L;
  EXPECT_NEAR(rms, 0.002, 0.002 * 0.01);
  const std::string json = slurp(path("n.json"));
  EXPECT_NE(json.find("\"achieved_rms\""), std::string::npos);
  EXPECT_NE(json.find("\"classes\""), std::string::npos);
  for (const char* bad : {" --on rough", " --rms 0.001", " --on middle --rms 0.001"}) {
    const Result b = run("mask-noise " + path("sphere.off") + " -o " + path("m.off") + bad);
    EXPECT_EQ(b.code, 2) << bad << ": " << b.out;
    EXPECT_FALSE(fs::exists(path("m.off")));
  }
}

}  // namespace
}  // namespace asperity
