// Charts the 2D and the 3D reports share (private to the postprocess library): histories against
// time, and the fragment-size histogram and cumulative distribution with the fitted laws.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "fdem/postprocess/fragments.hpp"
#include "fdem/postprocess/pictures.hpp"
#include "fdem/postprocess/run_report.hpp"

namespace fdem::postprocess {

inline constexpr double kMicro = 1e6;  // s → µs
inline constexpr double kMilli = 1e3;  // m → mm

std::vector<double> scaled(const std::vector<double>& v, double factor);

// A history against time in µs; left out when there is no series of two samples or more
// (results without that data, or a single frame).
void addHistory(std::vector<ReportPicture>& pictures, const std::filesystem::path& dir,
                const std::string& file, const std::string& caption, const std::string& title,
                const std::string& y_label, std::vector<ChartSeries> series);

// The files, titles and captions of the two fragment charts.
struct FragmentChartText {
  std::string sizes_file, sizes_title, sizes_caption, sizes_x_label;
  std::string cdf_file, cdf_title, cdf_caption, cdf_x_label;
};
// The histogram (when it has bins) and the cumulative distribution of resolved_sizes (when there
// are any) with the fits that are valid.
void addFragmentCharts(std::vector<ReportPicture>& pictures, const std::filesystem::path& dir,
                       const SizeHistogram& histogram, std::span<const double> resolved_sizes,
                       const WeibullFit& weibull, const PowerLawFit& power_law,
                       const FragmentChartText& text);

}  // namespace fdem::postprocess
