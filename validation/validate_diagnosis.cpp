// validate_diagnosis: the full concealed-effect set of the mismatch diagnosis
// (diagnosis/synthetic/concealed_effect_set.hpp) on the paper's calibration tests.
//   validate_diagnosis [--seeds N] [--out DIR] [--product FILE]
// For each test (single rib, single junction, in-plane rotation), each effect the
// generator can conceal there (none, rib plasticity, grip slack, strain stiffening: not
// in the library), N seeds (magnitudes drawn from the seed; load-cell noise 0.5, 1, 2 %
// of the peak and specimen modulus scatter 3, 10 % in turn), 1 and 3 repeats. Prints
// and writes (DIR/confusion.md, DIR/cases.csv) the confusion table, the identification
// rate, the magnitude recovery and the fit improvement.
#include <deal.II/base/mpi.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "diagnosis/synthetic/concealed_effect_set.hpp"

using namespace bg::diagnosis;

int main(int argc, char** argv) {
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  int seeds = 10;
  std::string out = "validation_diagnosis", product = std::string(BG_SOURCE_DIR) + "/meshes/SSLA20.prm";
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--seeds" && a + 1 < argc) seeds = std::atoi(argv[++a]);
    else if (s == "--out" && a + 1 < argc) out = argv[++a];
    else if (s == "--product" && a + 1 < argc) product = argv[++a];
    else {
      std::fprintf(stderr, "usage: validate_diagnosis [--seeds N] [--out DIR] [--product FILE]\n");
      return 2;
    }
  }
  if (seeds < 1) {
    std::fprintf(stderr, "error: --seeds must be >= 1\n");
    return 2;
  }
  std::filesystem::create_directories(out);
  bg::fem::CalibrationSettings cs;
  cs.rotation_grip_fraction = 0.2;
  DiagnosisSettings ds;
  std::vector<CaseOutcome> all;
  const std::vector<std::string> tests = {"single rib", "single junction", "in-plane rotation"};
  for (const auto& t : tests)
    for (const auto& e : effects_for(t))
      for (int rep : {1, 3})
        for (int k = 0; k < seeds; ++k) {
          // load-cell noise 0.5, 1 or 2 % of the peak; specimen modulus scatter 3 or 10 %
          const double noise = k % 3 == 0 ? 0.005 : k % 3 == 1 ? 0.01 : 0.02;
          const double mv = k % 2 == 0 ? 0.03 : 0.10;
          ConcealedCase c{t, e, static_cast<std::uint64_t>(1000 + 97 * k + rep), rep, noise, mv};
          std::ostringstream dir;
          dir << out << "/cases/" << t << "_" << e << "_r" << rep << "_s" << c.seed;
          std::string d = dir.str();
          for (char& ch : d)
            if (ch == ' ') ch = '_';
          CaseOutcome o = run_concealed_case(c, product, cs, ds, d);
          std::printf("%-17s %-17s r%d seed %4llu noise %.3f: %-24s %-15s %s%s (%.1f s)\n", t.c_str(), e.c_str(),
                      rep, static_cast<unsigned long long>(c.seed), noise, o.verdict.c_str(), o.named.c_str(),
                      o.correct ? "right" : "WRONG", o.correct && !expected_candidate(e).empty()
                          ? (std::string(o.magnitude_ok ? ", magnitude in 95 %" : ", magnitude OUT") +
                             (o.improved ? ", improved" : ", NOT improved by half")).c_str() : "",
                      o.seconds);
          std::fflush(stdout);
          all.push_back(o);
        }
  // confusion table: true effect (per test) x outcome
  const std::vector<std::string> cols = {"rib_plasticity", "grip_slack", "ambiguous", "partly explained",
                                         "mismatch not explained", "no significant mismatch"};
  auto column = [](const CaseOutcome& o) -> std::string {
    if (o.verdict == "explained") return o.named;
    if (o.verdict == "ambiguous") return "ambiguous";
    return o.verdict;
  };
  std::ostringstream md;
  md << "| test | concealed effect | cases | named: rib plasticity | named: grip slack | ambiguous | partly explained "
        "| not explained | no mismatch | right | magnitude in 95 % | improved >= half |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::ofstream csv(out + "/cases.csv");
  csv << "test,effect,repeats,seed,verdict,named,correct,magnitude_ok,improvement,truth,fitted,sigma\n";
  int right = 0, ident = 0, ident_n = 0, mag = 0, imp = 0;
  for (const auto& t : tests)
    for (const auto& e : effects_for(t)) {
      std::map<std::string, int> n;
      int cases = 0, ok = 0, m = 0, im = 0;
      for (const auto& o : all) {
        if (o.c.test != t || o.c.effect != e) continue;
        ++cases;
        ++n[column(o)];
        ok += o.correct;
        m += o.magnitude_ok;
        im += o.improved;
      }
      md << "| " << t << " | " << e << (expected_candidate(e).empty() && e != "none" ? " (not in library)" : "")
         << " | " << cases;
      for (const auto& c : cols) md << " | " << n[c];
      md << " | " << ok << "/" << cases << " | ";
      if (!expected_candidate(e).empty()) md << m << "/" << ok << " | " << im << "/" << ok;
      else md << "- | -";
      md << " |\n";
      right += ok;
      if (!expected_candidate(e).empty()) {
        ident += ok;
        ident_n += cases;
        mag += m;
        imp += im;
      }
    }
  for (const auto& o : all) {
    auto list = [](const std::vector<std::pair<std::string, double>>& v) {
      std::ostringstream s;
      for (std::size_t k = 0; k < v.size(); ++k) s << (k ? ";" : "") << v[k].first << "=" << v[k].second;
      return s.str();
    };
    csv << o.c.test << "," << o.c.effect << "," << o.c.repeats << "," << o.c.seed << "," << o.verdict << ","
        << o.named << "," << o.correct << "," << o.magnitude_ok << "," << o.improvement << "," << list(o.truth)
        << "," << list(o.fitted) << "," << list(o.sigma) << "\n";
  }
  char sum[512];
  std::snprintf(sum, sizeof sum,
                "\n%d cases, %d right (%.0f %%). In-library effects identified: %d/%d (%.0f %%); of those, "
                "magnitude inside the 95 %% interval %d/%d, fit in the located range improved by at least half "
                "%d/%d.\n",
                static_cast<int>(all.size()), right, 100.0 * right / all.size(), ident, ident_n,
                ident_n ? 100.0 * ident / ident_n : 0.0, mag, ident, imp, ident);
  md << sum;
  std::ofstream(out + "/confusion.md") << md.str();
  std::printf("\n%s", md.str().c_str());
  return 0;
}
