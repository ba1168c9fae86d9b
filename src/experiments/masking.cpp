#include "asperity/experiments/masking.h"

#include <cctype>
#include <chrono>
#include <sstream>

#include "asperity/applications/masking.h"
#include "asperity/core/errors.h"
#include "asperity/experiments/charts.h"
#include "asperity/metrics/distance.h"
#include "asperity/metrics/msdm.h"
#include "asperity/metrics/msdm2.h"
#include "experiments/common.h"

namespace asperity::experiments {
namespace {

// Table I of the paper (medium noise level; RMSE x 1e-3 in units of L).
const PaperTableI kPaperTableI[] = {{"bimba", 0.263, 0.436, 1.21, 1.22},
                                    {"lion", 0.354, 0.395, 1.04, 1.04},
                                    {"dyno", 0.176, 0.260, 0.73, 0.72},
                                    {"armadillo", 0.217, 0.239, 0.66, 0.66}};

Json version_json(const MaskingVersion& v) {
  return Json()
      .add("noised_vertices", v.noised_vertices)
      .add("amplitude", v.amplitude)
      .add("achieved_rms", v.achieved_rms)
      .add("rms_surface", v.rms_surface)
      .add("msdm", v.msdm)
      .add("msdm2", v.msdm2);
}

}  // namespace

const PaperTableI* paper_table_i(const std::string& name) {
  std::string lower = name;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const auto& p : kPaperTableI)
    if (lower.find(p.key) != std::string::npos) return &p;
  return nullptr;
}

MaskingResult run_masking_experiment(const std::vector<ExperimentInput>& inputs,
                                     const MaskingOptions& options, const ExperimentHooks& hooks) {
  const auto t_start = std::chrono::steady_clock::now();
  MaskingResult result;
  result.options = options;
  const RoughnessOptions& ro = options.roughness;
  const std::vector<double>& levels = options.levels;
  const double n_steps = static_cast<double>(inputs.size() * (1 + 2 * levels.size()));
  double step = 0;
  for (const ExperimentInput& in : inputs) {
    require_manifold(in.report, in.path, "the masking metrics need a manifold surface");
    MaskingMesh out = describe<MaskingMesh>(in);
    progress(hooks, "masking: roughness of " + in.name, step++ / n_steps);
    const Roughness r = compute_roughness(in, ro);
    if (hooks.roughness) hooks.roughness(in.path, r);
    out.curvature_radius = r.curvature_radius;
    const auto values = span_of(r.roughness);
    out.classes = two_means(values);
    out.classes.rough.clear();
    out.smooth_count = static_cast<int64_t>(in.mesh.V.rows()) - out.classes.rough_count;
    for (const double level : levels) {
      MaskingLevel lv;
      lv.level = level;
      for (int k = 0; k < 2; ++k) {
        const bool rough = k == 0;
        progress(
            hooks,
            "masking: " + in.name + " level " + fmt(level) + " on " + (rough ? "rough" : "smooth"),
            step++ / n_steps);
        MaskingVersion& v = rough ? lv.rough : lv.smooth;
        const MaskNoiseResult noise =
            mask_noise(in.mesh, values,
                       {.target = rough ? NoiseClass::Rough : NoiseClass::Smooth,
                        .rms = level,
                        .seed = options.seed});
        v.noised_vertices = noise.noised_vertices;
        v.amplitude = noise.amplitude;
        v.achieved_rms = noise.achieved_rms;
        const TriMesh noised{noise.V, in.mesh.F};
        v.msdm = compute_msdm(in, noised).value;
        v.msdm2 = compute_msdm2(in, noised).value;
        v.rms_surface =  // a fraction of L
            surface_distance(in.mesh, noised, {.samples_per_vertex = options.samples_per_vertex})
                .rms();
      }
      out.levels.push_back(lv);
    }
    result.meshes.push_back(std::move(out));
  }
  result.seconds = seconds_since(t_start);
  return result;
}

Report masking_report(const MaskingResult& result) {
  const MaskingOptions& o = result.options;
  std::stringstream md;
  md << "# Masking experiment (Lavoue 2009, Table I)\n\n"
     << "Roughness scale eps = " << fmt(o.roughness.scale) << " L, curvature radius rule "
     << std::string(roughness_radius_rule_name(o.roughness.radius_rule)) << "; noise seed "
     << o.seed
     << "; noise U(-a, a) per coordinate on one 2-means class, a set so that the RMS vertex "
        "displacement over all vertices equals the level (fraction of L). MSDM2 is the "
        "symmetric value; RMS surf. is the symmetric RMS surface distance in L.\n\n";
  std::string summary =
      "## Summary side by side with the paper (Table I, medium level)\n\n" +
      markdown_header({"mesh", "level", "MSDM rough", "MSDM smooth", "paper rough", "paper smooth",
                       "MSDM2 rough", "MSDM2 smooth", "masking (MSDM / MSDM2)"});
  Json meshes_json;
  std::vector<std::string> bar_groups;
  std::vector<std::vector<double>> bar_msdm, bar_msdm2;
  for (const MaskingMesh& m : result.meshes) {
    const int64_t n = m.classes.rough_count + m.smooth_count;
    md << "## " << m.name << " (" << m.vertices << " vertices)\n\n"
       << "Classes: " << m.classes.rough_count << " rough ("
       << fixed(100.0 * static_cast<double>(m.classes.rough_count) / static_cast<double>(n), 1)
       << " %), " << m.smooth_count << " smooth; centres " << fmt(m.classes.rough_centre) << " and "
       << fmt(m.classes.smooth_centre) << " (1/L). Curvature radius " << fmt(m.curvature_radius)
       << " L.\n\n"
       << markdown_header({"level (L)", "noise on", "noised vertices", "a (L)", "RMS vertex (L)",
                           "RMS surf. (L)", "MSDM", "MSDM2"});
    Json levels_json;
    const PaperTableI* paper = paper_table_i(m.name);
    for (const MaskingLevel& lv : m.levels) {
      for (const MaskingVersion* v : {&lv.rough, &lv.smooth})
        md << markdown_row({fmt(lv.level), v == &lv.rough ? "rough" : "smooth",
                            std::to_string(v->noised_vertices), fmt(v->amplitude),
                            fmt(v->achieved_rms), fmt(v->rms_surface), fixed(v->msdm, 3),
                            fixed(v->msdm2, 3)});
      levels_json.add(fmt(lv.level, 6),
                      Json()
                          .add("rough", version_json(lv.rough))
                          .add("smooth", version_json(lv.smooth))
                          .add("masking_msdm", static_cast<int64_t>(lv.masking_msdm()))
                          .add("masking_msdm2", static_cast<int64_t>(lv.masking_msdm2())));
      summary += markdown_row({m.name, fmt(lv.level), fixed(lv.rough.msdm, 3),
                               fixed(lv.smooth.msdm, 3), paper ? fixed(paper->msdm_rough, 3) : "-",
                               paper ? fixed(paper->msdm_smooth, 3) : "-", fixed(lv.rough.msdm2, 3),
                               fixed(lv.smooth.msdm2, 3),
                               std::string(lv.masking_msdm() ? "yes" : "no") + " / " +
                                   (lv.masking_msdm2() ? "yes" : "no")});
      bar_groups.push_back(m.name + " " + fmt(lv.level));
      bar_msdm.push_back({lv.rough.msdm, lv.smooth.msdm});
      bar_msdm2.push_back({lv.rough.msdm2, lv.smooth.msdm2});
    }
    md << "\n";
    Json mesh_json;
    mesh_json.add("path", m.path)
        .add("vertices", m.vertices)
        .add("faces", m.faces)
        .add("bbox_side", m.bbox_side)
        .add("curvature_radius", m.curvature_radius)
        .add("classes", Json()
                            .add("rough", m.classes.rough_count)
                            .add("smooth", m.smooth_count)
                            .add("rough_centre", m.classes.rough_centre)
                            .add("smooth_centre", m.classes.smooth_centre))
        .add("levels", levels_json);
    if (paper)
      mesh_json.add("paper_table_i", Json()
                                         .add("msdm_rough", paper->msdm_rough)
                                         .add("msdm_smooth", paper->msdm_smooth)
                                         .add("rmse_rough", paper->rmse_rough * 1e-3)
                                         .add("rmse_smooth", paper->rmse_smooth * 1e-3));
    meshes_json.add(m.name, mesh_json);
  }
  md << summary
     << "\nThe paper's values are for its medium level only (its RMSE was 0.66e-3 to 1.22e-3 L, "
        "closest to the level 0.001).\n\n![MSDM](msdm.svg)\n\n![MSDM2](msdm2.svg)\n";
  Json j;
  j.add("experiment", std::string("masking"))
      .add("scale", o.roughness.scale)
      .add("seed", static_cast<int64_t>(o.seed))
      .add("samples_per_vertex", o.samples_per_vertex)
      .add("meshes", meshes_json);
  const std::vector<std::string> versions = {"rough-noised", "smooth-noised"};
  return make_report(md.str(), j, result.seconds,
                     {{"msdm.svg", bar_chart_svg("MSDM: noise on rough vs smooth", bar_groups,
                                                 versions, bar_msdm)},
                      {"msdm2.svg", bar_chart_svg("MSDM2: noise on rough vs smooth", bar_groups,
                                                  versions, bar_msdm2)}});
}

}  // namespace asperity::experiments
