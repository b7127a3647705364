#include "apps/common/preparation_history.hpp"

#include <cmath>

#include "apps/common/plot.hpp"
#include "dem/atomic_file.hpp"

namespace bg::apps {

void write_preparation_history(const dem::SamplePreparation& prep, const std::string& csv, const std::string& png,
                               const std::string& title) {
  const auto names = prep.phase_names();
  {
    dem::AtomicOfstream out(csv);
    out << "time_s,phase,phase_name,kinetic_energy_J,unbalanced_ratio,bed_height_m,plate_stress_Pa,contacts\n";
    for (const auto& r : prep.history()) {
      std::string name = r.phase >= 0 && r.phase < static_cast<int>(names.size()) ? names[r.phase] : "";
      for (char& c : name)
        if (c == ',') c = ';';
      out << r.time << ',' << r.phase << ',' << name << ',' << r.kinetic << ','
          << (std::isfinite(r.ratio) ? r.ratio : NAN) << ',' << r.bed << ',' << r.plate_stress << ',' << r.contacts
          << '\n';
    }
    out.commit();
  }
  if (png.empty()) return;
  gnuplot_png("set datafile separator ','\nset multiplot layout 2,1 title '" + title + "'\n"
              "set xlabel 'time [s]'\nset ylabel 'bed height [m]'\nset grid\n"
              "plot '" + csv + "' every ::1 using 1:6 with lines lw 2 title 'bed height'\n"
              "set ylabel 'ratio / energy'\nset logscale y\nset format y '10^{%L}'\n"
              "plot '" + csv + "' every ::1 using 1:5 with lines title 'mean unbalanced-force ratio', "
              "'' every ::1 using 1:4 with lines title 'kinetic energy [J]'\nunset multiplot",
              png);
}

}  // namespace bg::apps
