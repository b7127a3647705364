// PNG figures drawn by gnuplot (Debian's gnuplot-nox, installed by scripts/setup.sh).
// The picture is rendered to a temporary name and renamed; without gnuplot a warning
// is printed and no picture is made (the CSV beside it holds the data).
#pragma once
#include <string>

namespace bg::apps {

/// Runs the gnuplot commands `body` with the terminal set to a PNG of the given size
/// writing `png`. Returns false (after a warning) if gnuplot is missing or fails.
bool gnuplot_png(const std::string& body, const std::string& png, int width = 1000,
                 int height = 700);

}  // namespace bg::apps
