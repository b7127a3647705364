#include "plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "dem/atomic_file.hpp"

namespace bg::apps {

bool gnuplot_png(const std::string& body, const std::string& png, int width, int height) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    std::fprintf(stderr, "warning: gnuplot not found, %s not drawn\n", png.c_str());
    return false;
  }
  const std::string tmp_png = dem::temporary_name(png) + ".png";
  const std::string script = dem::temporary_name(png) + ".gp";
  {
    std::ofstream gp(script);
    gp << "set terminal pngcairo size " << width << "," << height << " font 'sans,11'\n"
       << "set output '" << tmp_png << "'\n"
       << body << "\n";
  }
  const int rc = std::system(("gnuplot '" + script + "' 2>/dev/null").c_str());
  std::remove(script.c_str());
  if (rc != 0) {
    std::remove(tmp_png.c_str());
    std::fprintf(stderr, "warning: gnuplot failed, %s not drawn\n", png.c_str());
    return false;
  }
  dem::commit_file(tmp_png, png);
  return true;
}

}  // namespace bg::apps
