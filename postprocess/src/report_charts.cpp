// Charts the 2D and the 3D reports share (see report_charts.hpp).
#include "report_charts.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace fdem::postprocess {

namespace fs = std::filesystem;

std::vector<double> scaled(const std::vector<double>& v, double factor) {
  std::vector<double> out(v.size());
  std::transform(v.begin(), v.end(), out.begin(), [&](double x) { return factor * x; });
  return out;
}

// A history against time in µs; left out when there is no series of two samples or more
// (results without that data, or a single frame).
void addHistory(std::vector<ReportPicture>& pictures, const fs::path& dir, const std::string& file,
                const std::string& caption, const std::string& title, const std::string& y_label,
                std::vector<ChartSeries> series) {
  if (series.empty() || series.front().x.size() < 2) return;
  Chart chart;
  chart.title = title;
  chart.x_label = "time (µs)";
  chart.y_label = y_label;
  chart.series = std::move(series);
  plotChart(chart, dir / file);
  pictures.push_back({file, caption});
}

void addFragmentCharts(std::vector<ReportPicture>& pictures, const fs::path& dir,
                       const SizeHistogram& histogram, std::span<const double> resolved_sizes,
                       const WeibullFit& weibull_fit, const PowerLawFit& power_law,
                       const FragmentChartText& text) {
  if (histogram.counts.empty()) return;
  Chart chart;
  chart.kind = Chart::Kind::kBars;
  chart.title = text.sizes_title;
  chart.x_label = text.sizes_x_label;
  chart.y_label = "pieces";
  chart.log_x = true;
  ChartSeries bars{"pieces", {}, {}};
  for (std::size_t b = 0; b < histogram.counts.size(); ++b) {
    // Bins are equal in log d: the centre is the geometric mean of the edges.
    bars.x.push_back(kMilli * std::sqrt(histogram.edges[b] * histogram.edges[b + 1]));
    bars.y.push_back(static_cast<double>(histogram.counts[b]));
  }
  chart.series.push_back(std::move(bars));
  plotChart(chart, dir / text.sizes_file);
  pictures.push_back({text.sizes_file, text.sizes_caption});

  const CumulativeDistribution cdf = cumulativeDistribution(resolved_sizes);
  Chart cumulative;
  cumulative.title = text.cdf_title;
  cumulative.x_label = text.cdf_x_label;
  cumulative.y_label = "fraction no larger";
  cumulative.log_x = true;
  cumulative.series.push_back({"measured", scaled(cdf.size, kMilli), cdf.fraction});
  if (weibull_fit.valid || power_law.valid) {
    ChartSeries weibull{fmt::format("Weibull k = {:.3g}", weibull_fit.shape_k), {}, {}};
    ChartSeries power{fmt::format("power law b = {:.3g}", power_law.exponent_b), {}, {}};
    const double lo = cdf.size.front(), hi = cdf.size.back();
    constexpr int kSamples = 100;
    for (int i = 0; i <= kSamples; ++i) {
      const double d = lo * std::pow(hi / lo, static_cast<double>(i) / kSamples);
      weibull.x.push_back(kMilli * d);
      weibull.y.push_back(1.0 -
                          std::exp(-std::pow(d / weibull_fit.scale_lambda, weibull_fit.shape_k)));
      power.x.push_back(kMilli * d);
      power.y.push_back(1.0 - std::pow(d / power_law.size_min, -power_law.exponent_b));
    }
    if (weibull_fit.valid) cumulative.series.push_back(std::move(weibull));
    if (power_law.valid) cumulative.series.push_back(std::move(power));
  }
  if (!cdf.size.empty()) {
    plotChart(cumulative, dir / text.cdf_file);
    pictures.push_back({text.cdf_file, text.cdf_caption});
  }
}

}  // namespace fdem::postprocess
