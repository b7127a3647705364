// diagnose: where a recording and the simulation of the same test differ, which missing
// physics explains it, with its fitted parameters, and the improved parameter file.
//   diagnose params.prm
// The .prm names the test, the baseline model's parameter file (for a calibration test:
// the product file) and the recording (CSV, units in the headers). Outputs in the output
// directory: report.md, diagnosis.json, curves.csv, diagnosis.png, improved_<file>.prm.
// The pipeline is diagnosis/diagnosis.hpp; the calibration tests' candidates are in
// diagnosis/calibration_scenario.hpp.
#include <deal.II/base/multithread_info.h>
#include <deal.II/base/parameter_handler.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "apps/common/plot.hpp"
#include "apps/common/prm_input.hpp"
#include "diagnosis/calibration_scenario.hpp"
#include "diagnosis/diagnosis.hpp"
#include "diagnosis/pullout_scenario.hpp"
#include "diagnosis/report.hpp"

namespace fs = std::filesystem;
using bg::apps::InputError;
using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

namespace {
void declare(ParameterHandler& prm) {
  prm.enter_subsection("Diagnosis");
  prm.declare_entry("test", "single rib", Patterns::Selection("single rib|single junction|in-plane rotation|pullout"),
                    "The recorded test: single rib, single junction, in-plane rotation (the paper's calibration "
                    "tests), pullout [-]");
  prm.declare_entry("model parameter file", "../../meshes/SSLA20.prm", Patterns::Anything(),
                    "The baseline model: for a calibration test the product file, for a pull-out a coupled_pullout "
                    ".prm; relative to this .prm's folder [-]");
  prm.declare_entry("recording", "example_single_rib.csv", Patterns::Anything(),
                    "The recording (CSV, a unit in each header); relative to this .prm's folder [-]");
  prm.declare_entry("output directory", "output/diagnose", Patterns::Anything(), "Created if missing [-]");
  prm.declare_entry("jobs", "2", Patterns::Integer(1, 64), "Simulations run side by side [-]");
  prm.leave_subsection();
  prm.enter_subsection("Calibration test");
  prm.declare_entry("elements per rib", "6", Patterns::Integer(1, 100), "Beam elements per rib [-]");
  prm.declare_entry("rotation grip fraction", "0.2", Patterns::Double(),
                    "Rotation test: ribs gripped at this fraction of the pitch from the junction centre [-]");
  prm.leave_subsection();
  prm.enter_subsection("Pull-out");
  prm.declare_entry("sample file", "", Patterns::Anything(),
                    "The prepared sample every run starts from (a coupled_pullout run's sample.h5); relative to "
                    "this .prm's folder [-]");
  prm.declare_entry("coupled_pullout", "", Patterns::Anything(),
                    "The coupled_pullout binary; empty: the one beside diagnose [-]");
  prm.declare_entry("threads per run", "1", Patterns::Integer(1, 64), "Solver threads of each run [-]");
  prm.declare_entry("run folder", "", Patterns::Anything(),
                    "Cache of the runs (reused by later diagnoses); empty: <output directory>/runs [-]");
  prm.declare_entry("refit ballast-grid friction", "true", Patterns::Bool(),
                    "Refit Grid/friction as the baseline's own parameter before the candidates [-]");
  prm.declare_entry("measure roughness", "true", Patterns::Bool(),
                    "Measure the DEM's chaotic roughness first (the baseline rerun with the ballast-grid friction "
                    "changed by one part in a million: on one sample the two curves part by ~10 % of the force's "
                    "range within millimetres) and take it as a floor under the model scatter [-]");
  prm.declare_entry("roughness probes", "1", Patterns::Integer(1, 20),
                    "Reruns of the baseline that measure the roughness, side by side, each with another "
                    "perturbation of one to two parts in a million: the roughness is twice the mean variance "
                    "between them and the baseline; one probe's estimate is off by a factor of about 1.5 either way "
                    "(measured at paper size), more probes average it [-]");
  prm.declare_entry("refit ballast friction", "false", Patterns::Bool(),
                    "Refit the ballast's own friction (Contact/friction, 0.3-1.0) as a baseline parameter too, "
                    "when its calibration is uncertain: a mis-calibrated ballast is then not taken for missing "
                    "physics, but a rolling resistance, which strengthens the ballast alike, is then mostly "
                    "absorbed by the refit [-]");
  prm.declare_entry("realisations", "1", Patterns::Integer(1, 64),
                    "Every simulation the mean of this many realisations on the sample (the ballast-grid friction "
                    "changed by 10 k parts in a million, another contact network each): the DEM's chaos "
                    "averaged, about 1/sqrt(n) of one run's roughness, at n times the cost; the scatter between "
                    "samples is not averaged. Experimental: on the one concealed case measured it did worse than "
                    "one run (README); leave it at 1 [-]");
  prm.declare_entry("junction yield candidate", "false", Patterns::Bool(),
                    "Offer junction yield in rotation (the calibration candidate's elasto-plastic junction, "
                    "yield angle 0.3-3 degrees) as a candidate, for an FE grid whose product does not yield in "
                    "rotation already. Off by default: a paper-size pull-out's junctions turn through that range "
                    "(up to 6.7 degrees), but its strongest yield moved the mean force by 1 %, within the DEM's "
                    "chaos, so a pull-out cannot tell it; diagnose it on the in-plane rotation test [-]");
  prm.declare_entry("rib plasticity candidate", "false", Patterns::Bool(),
                    "Offer rib material nonlinearity (the calibration candidate's elasto-plastic ribs, yield strain "
                    "0.3-4 %, post-yield stiffness ratio 0.1-0.9) as a candidate, for an FE grid whose product's ribs do "
                    "not yield already. Off by default: not yet in the reduced-box concealed set (README: what it does "
                    "to a paper-size pull-out) [-]");
  prm.declare_entry("ballast shape candidate", "false", Patterns::Bool(),
                    "Offer ballast shape and grading as a candidate: angular, graded ballast (irregular 8-ball "
                    "clumps, elongation = flatness = an aspect ratio 0.7-1, graded 31.5-63 mm) in place of the "
                    "model's, each value tried a sample of its own prepared from the model's file (the starting "
                    "grid's values, the screening taking two of them: five preparations, each as long as the "
                    "model's own sample's; cached in the run folder) [-]");
  prm.declare_entry("shape seed", "0", Patterns::Integer(0),
                    "The preparation seed of the ballast-shape candidate's samples; 0: the model file's "
                    "(Preparation/seed) [-]");
  prm.declare_entry("shape samples", "1", Patterns::Integer(1),
                    "Samples of the ballast-shape candidate's ballast per value (seeds seed + 1000 k): its curve "
                    "is their mean, and from 2 on it is judged against their own scatter (angular graded "
                    "ballast packs and bears far more variably than two-ball clumps in a small box) with the "
                    "likelihood's log-determinant added to its BIC; n times the preparations and runs [-]");
  prm.declare_entry("model scatter", "0.05", Patterns::Double(),
                    "The DEM's sample-to-sample scatter as a fraction of each channel's recorded range, a model "
                    "discrepancy beside the recording's noise (two paper-size SSLA30 samples differ by ~0.2 of the "
                    "peak force) [-]");
  prm.declare_entry("porosity scatter", "-1", Patterns::Double(),
                    "The porosity's scatter between samples as a porosity (standard deviation; its level differs "
                    "between samples, another packing, more than its range along a pull); negative: the model "
                    "scatter's fraction of its range [-]");
  prm.declare_entry("model scatter correlation", "0.25", Patterns::Double(),
                    "Its correlation length along the displacement as a fraction of the recorded range (another "
                    "sample shifts whole stretches of the curve); 0: independent at every point [-]");
  prm.leave_subsection();
  prm.enter_subsection("Criteria");
  prm.declare_entry("locate threshold", "4", Patterns::Double(),
                    "A window's mean residual counts as a mismatch beyond this many standard errors [sigma]");
  prm.declare_entry("strong evidence", "10", Patterns::Double(),
                    "BIC gain over the refitted baseline for naming a candidate (Kass & Raftery: >10 very strong) [-]");
  prm.declare_entry("ambiguity margin", "6", Patterns::Double(),
                    "Best and runner-up closer than this in BIC: ambiguous [-]");
  prm.declare_entry("explained chi2 per point", "2", Patterns::Double(),
                    "chi2 / dof above this after the best fit: only partly explained [-]");
  prm.declare_entry("explained improvement", "0.5", Patterns::Double(0.0, 1.0),
                    "An explanation removes at least this fraction of the refitted baseline's RMS misfit over the "
                    "located ranges; less: partly explained [-]");
  prm.declare_entry("replicates", "6", Patterns::Integer(0, 20),
                    "A chaotic model (the pull-out DEM): the best candidate and the refitted baseline are rerun "
                    "at their fitted values on this many fresh realisations (the ballast-grid friction changed by "
                    "3, 4, ... parts in a million) and the candidate is named only if the BIC gain of its mean "
                    "replicate curve over the baseline's, less twice its jackknife standard error, reaches the "
                    "strong evidence; the baseline's chi2 over them also sets how far a fitted value's 95 % "
                    "interval reaches, and a checked candidate's interval is widened by the spread of its value "
                    "between realisations; 0: no check, else at least 2 [-]");
  prm.declare_entry("starting grid", "5", Patterns::Integer(1, 20),
                    "Starting values per candidate parameter tried before Levenberg-Marquardt [-]");
  prm.declare_entry("full fits", "2", Patterns::Integer(1, 20),
                    "Candidates fitted with real simulations at least (the best by the screening's predicted gain; "
                    "any with a predicted gain and the roughness control are fitted too) [-]");
  prm.declare_entry("profile scan", "0", Patterns::Integer(0, 50),
                    "A chaotic model: a fitted one-parameter candidate is also run at this many points across its "
                    "range (each again with the baseline moved along its valley), so that its 95 % interval spans "
                    "a flat stretch the fit never reached; 0: no separate scan, the fit's starting grid (the same "
                    "kind of points, `starting grid` of them) is the profile, its interval interpolated between "
                    "them [-]");
  prm.leave_subsection();
}

fs::path beside(const std::string& prm_file, const std::string& p) {
  fs::path q(p);
  return q.is_relative() ? fs::absolute(prm_file).parent_path() / q : q;
}
}  // namespace

int main(int argc, char** argv) {
  dealii::MultithreadInfo::set_thread_limit(1);  // deal.II's own task threads off (ours are explicit)
  return bg::apps::run_guarded([&]() -> int {
    if (argc != 2) throw InputError("usage: diagnose params.prm");
    const auto t0 = std::chrono::steady_clock::now();
    ParameterHandler prm;
    declare(prm);
    bg::apps::parse_prm(prm, argv[1]);
    prm.enter_subsection("Diagnosis");
    const std::string test = prm.get("test");
    const fs::path model = beside(argv[1], prm.get("model parameter file"));
    const fs::path recording = beside(argv[1], prm.get("recording"));
    const fs::path out = prm.get("output directory");
    const int jobs = prm.get_integer("jobs");
    prm.leave_subsection();
    prm.enter_subsection("Calibration test");
    bg::fem::CalibrationSettings cs;
    cs.elements_per_rib = prm.get_integer("elements per rib");
    cs.rotation_grip_fraction = bg::apps::get_positive(prm, "rotation grip fraction");
    prm.leave_subsection();
    bg::diagnosis::DiagnosisSettings ds;
    prm.enter_subsection("Criteria");
    ds.locate_threshold = bg::apps::get_positive(prm, "locate threshold");
    ds.strong = bg::apps::get_positive(prm, "strong evidence");
    ds.ambiguity = bg::apps::get_nonnegative(prm, "ambiguity margin");
    ds.explained_chi2 = bg::apps::get_positive(prm, "explained chi2 per point");
    ds.fit.grid_points = prm.get_integer("starting grid");
    ds.full_fits = prm.get_integer("full fits");
    ds.profile_scan = prm.get_integer("profile scan");
    ds.replicates = prm.get_integer("replicates");
    if (ds.replicates == 1)
      throw InputError("Criteria/replicates = 1: one replicate has no spread to judge its gain by; allowed: 0 (no "
                       "check) or 2 to 20");
    ds.explained_improvement = prm.get_double("explained improvement");
    prm.leave_subsection();
    ds.jobs = jobs;
    prm.enter_subsection("Pull-out");
    bg::diagnosis::PulloutScenarioSettings ps;
    ps.sample_file = prm.get("sample file").empty() ? "" : beside(argv[1], prm.get("sample file")).string();
    ps.app = prm.get("coupled_pullout").empty()
                 ? (fs::absolute(fs::path(argv[0])).parent_path() / "coupled_pullout").string()
                 : beside(argv[1], prm.get("coupled_pullout")).string();
    ps.threads = prm.get_integer("threads per run");
    ps.work_dir = prm.get("run folder").empty() ? (out / "runs").string() : prm.get("run folder");
    ps.refit_friction = prm.get_bool("refit ballast-grid friction");
    ps.refit_ballast_friction = prm.get_bool("refit ballast friction");
    ps.measure_roughness = prm.get_bool("measure roughness");
    ds.roughness_probes = prm.get_integer("roughness probes");
    ps.junction_yield = prm.get_bool("junction yield candidate");
    ps.rib_plasticity = prm.get_bool("rib plasticity candidate");
    ps.ballast_shape = prm.get_bool("ballast shape candidate");
    ps.shape_seed = prm.get_integer("shape seed");
    ps.shape_samples = prm.get_integer("shape samples");
    ps.realisations = prm.get_integer("realisations");
    ps.model_scatter = bg::apps::get_nonnegative(prm, "model scatter");
    ps.scatter_correlation = bg::apps::get_nonnegative(prm, "model scatter correlation");
    if (prm.get_double("porosity scatter") >= 0) ps.channel_scatter["porosity"] = prm.get_double("porosity scatter");
    prm.leave_subsection();
    if (!fs::exists(model)) throw InputError("parameter 'Diagnosis/model parameter file' = " + model.string() + ": no such file");
    if (!fs::exists(recording)) throw InputError("parameter 'Diagnosis/recording' = " + recording.string() + ": no such file");
    if (test == "pullout" && (ps.sample_file.empty() || !fs::exists(ps.sample_file)))
      throw InputError("parameter 'Pull-out/sample file' = '" + ps.sample_file +
                       "': a pull-out diagnosis needs a prepared sample (a coupled_pullout run's sample.h5)");
    if (test == "pullout" && !fs::exists(ps.app))
      throw InputError("parameter 'Pull-out/coupled_pullout' = " + ps.app + ": no such file");
    ps.base_prm = model.string();
    std::unique_ptr<bg::diagnosis::Scenario> sc;
    try {
      if (test == "pullout") sc = std::make_unique<bg::diagnosis::PulloutScenario>(ps);
      else
        sc = std::make_unique<bg::diagnosis::CalibrationScenario>(bg::diagnosis::calibration_test_from(test),
                                                                   model.string(), cs);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    bg::diagnosis::Recording rec;
    try {
      rec = bg::diagnosis::read_recording(recording.string(), sc->schema());
      sc->compared_range(rec);  // checks the overlap with the simulated test
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    std::printf("diagnose: %s, recording %s (%zu repeat%s), model %s\n", test.c_str(), recording.c_str(),
                rec.repeats.size(), rec.repeats.size() > 1 ? "s" : "", model.c_str());
    bg::diagnosis::Diagnosis d;
    try {
      d = bg::diagnosis::diagnose(rec, *sc, ds, [](const std::string& m) {
        std::printf("  %s\n", m.c_str());
        std::fflush(stdout);
      });
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    fs::create_directories(out);
    // the improved file takes a candidate only when the verdict names it with confidence
    const bool confident = d.verdict == bg::diagnosis::Verdict::explained;
    const int chosen = d.best >= 0 && confident ? [&] {
      const auto cands = sc->candidates();
      for (std::size_t c = 0; c < cands.size(); ++c)
        if (cands[c].key == d.candidates[d.best].key) return static_cast<int>(c);
      return -1;
    }() : -1;
    const std::vector<double>& values = chosen >= 0 ? d.candidates[d.best].raw : d.refit.raw;
    const fs::path improved = out / ("improved_" + model.filename().string());
    const std::vector<std::string> lines = sc->write_parameter_file(chosen, values, rec, improved.string());
    bg::diagnosis::write_curves_csv(d, (out / "curves.csv").string());
    // figure: recording, baseline, refitted baseline, improved model; located ranges shaded
    std::string body = "set termoption noenhanced\nset datafile separator ','\nset key top left\nset grid\n";
    body += "set xlabel '" + rec.control + " [" + d.control_unit + "]'\nset ylabel '" + d.channels[0].name + " [" +
            bg::diagnosis::base_unit(d.channels[0].name) + "]'\n";
    int obj = 1;
    for (const auto& r : d.refit.located.at(d.channels[0].name))
      body += "set object " + std::to_string(obj++) + " rect from " + std::to_string(r.x0 * d.control_scale) +
              ", graph 0 to " + std::to_string(r.x1 * d.control_scale) +
              ", graph 1 fc rgb '#ffe0e0' fs solid 0.6 noborder behind\n";
    body += "set title '" + test + ": " + bg::diagnosis::verdict_name(d.verdict) + "'\n";
    body += "plot '" + (out / "curves.csv").string() +
            "' every ::1 using 1:2 with points pt 7 ps 0.5 lc rgb 'black' title 'recording', '' every ::1 using 1:4 "
            "with lines lw 2 dt 2 lc rgb 'gray40' title 'baseline (parameter file)', '' every ::1 using 1:5 with "
            "lines lw 2 lc rgb 'blue' title 'baseline refitted'";
    if (d.best >= 0)
      body += ", '' every ::1 using 1:6 with lines lw 2 lc rgb 'red' title '" + d.candidates[d.best].key + "'";
    body += "\n";
    const bool png = bg::apps::gnuplot_png(body, (out / "diagnosis.png").string());
    bg::diagnosis::write_report(d, lines, png ? "diagnosis.png" : "", (out / "report.md").string());
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    bg::diagnosis::write_json(d, lines, wall, (out / "diagnosis.json").string());
    std::printf("verdict: %s\n  %s\n", bg::diagnosis::verdict_name(d.verdict), d.statement.c_str());
    if (d.best >= 0) {
      const auto& b = d.candidates[d.best];
      for (std::size_t j = d.refit.values.size(); j < b.values.size(); ++j)
        std::printf("  %s = %.4g, 95 %% interval %.3g to %.3g %s\n", b.values[j].name.c_str(),
                    b.values[j].value * b.values[j].display_scale, b.values[j].low95 * b.values[j].display_scale,
                    b.values[j].high95 * b.values[j].display_scale, b.values[j].display_unit.c_str());
      std::printf("  fit in the located range %.0f %% better\n", 100 * d.improvement);
    }
    std::printf("written: %s (report.md, diagnosis.json, curves.csv%s, %s) in %.1f s\n", out.c_str(),
                png ? ", diagnosis.png" : "", improved.filename().c_str(), wall);
    return 0;
  });
}
