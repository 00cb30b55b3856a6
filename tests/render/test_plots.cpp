// Plots: distribution heat maps, slices and the comparison sheet are valid PNGs of the
// documented layout; unobserved cells and holes are drawn as documented.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "image/plots.h"
#include "math/errors.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
#include "table/table_interpolator.h"
#include "test_brdfs.h"

using namespace brdfmap;

namespace {

struct DecodedPng {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> pixels;
  const unsigned char* at(int x, int y) const {
    return &pixels[3 * (static_cast<std::size_t>(y) * width + x)];
  }
};

DecodedPng decode_png(std::vector<unsigned char> bytes) {
  OIIO::Filesystem::IOMemReader reader(bytes.data(), bytes.size());
  auto input = OIIO::ImageInput::open("memory.png", nullptr, &reader);
  REQUIRE(input);
  REQUIRE(std::string(input->format_name()) == "png");
  DecodedPng png;
  png.width = input->spec().width;
  png.height = input->spec().height;
  png.channels = input->spec().nchannels;
  REQUIRE(png.channels == 3);
  png.pixels.resize(3 * static_cast<std::size_t>(png.width) * png.height);
  REQUIRE(input->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, png.pixels.data()));
  return png;
}

/// A lobe on a 30 x 72 (theta_h, phi_h) grid; d is unobserved above 60 degrees.
DistributionPlotData lobe_data() {
  DistributionPlotData data;
  for (int i = 0; i < 30; ++i) data.fitted.theta_h.push_back(degrees_to_radians(1.5 + 3.0 * i));
  for (int j = 0; j < 72; ++j) data.fitted.phi_h.push_back(degrees_to_radians(2.5 + 5.0 * j));
  for (const double theta : data.fitted.theta_h) {
    for (const double phi : data.fitted.phi_h) {
      data.fitted.values.push_back(std::exp(-std::pow(theta / (0.2 + 0.1 * std::cos(2 * phi)), 2)));
    }
  }
  data.observed = data.fitted;
  data.observed.observed.resize(data.fitted.values.size());
  for (std::size_t c = 0; c < data.observed.values.size(); ++c) {
    const bool seen = data.fitted.theta_h[c / 72] < degrees_to_radians(60.0);
    data.observed.observed[c] = seen;
    data.observed.values[c] =
        seen ? data.observed.values[c] * (1.0 + 0.2 * std::sin(c * 1.7)) : 0.0;
  }
  data.title = "synthetic lobe";
  return data;
}

bool is_hatch(const unsigned char* p) {
  return p[0] == p[1] && p[1] == p[2] && (p[0] == 217 || p[0] == 115);
}

}  // namespace

TEST_CASE("Distribution plot: d and f side by side, unobserved cells hatched") {
  const DistributionPlotData data = lobe_data();
  const PlotStyle style;
  const DecodedPng png = decode_png(plot_distribution_png(data, style));
  // Layout documented in plots.cpp: left 80, two panels with a 70 gap, colour bar + labels.
  REQUIRE(png.width == 80 + 2 * style.panel_width + 70 + 30 + 110);
  REQUIRE(png.height == 70 + style.panel_height + 90);
  // theta_h from 75 to 90 degrees: the top sixth of the panel. Sample a column of it.
  const int top = 70, d_left = 80, f_left = 80 + style.panel_width + 70;
  int hatch_d = 0, hatch_f = 0;
  for (int y = top + 2; y < top + style.panel_height / 8; ++y) {
    for (int x = 10; x < 30; ++x) {
      hatch_d += is_hatch(png.at(d_left + x, y));
      hatch_f += is_hatch(png.at(f_left + x, y));
    }
  }
  REQUIRE(hatch_d == (style.panel_height / 8 - 2) * 20);
  REQUIRE(hatch_f == 0);
  // Near theta_h = 0 both panels show the top of the colour map (viridis yellow: r, g > b).
  const unsigned char* peak = png.at(f_left + 40, top + style.panel_height - 2);
  REQUIRE(peak[0] > 200);
  REQUIRE(peak[2] < 100);
  // Text was drawn: the title row is not all white.
  int dark = 0;
  for (int x = 0; x < png.width; ++x) {
    for (int y = 8; y < 30; ++y) dark += png.at(x, y)[0] < 128;
  }
  REQUIRE(dark > 20);

  DistributionPlotData only_f;
  only_f.fitted = data.fitted;
  REQUIRE(decode_png(plot_distribution_png(only_f)).width == 80 + style.panel_width + 30 + 110);
  DistributionPlotData broken = data;
  broken.observed.values.pop_back();
  REQUIRE_THROWS_AS(plot_distribution_png(broken), InvalidArgument);
}

TEST_CASE("Slices pick the nearest grid lines and leave unobserved points out") {
  const DistributionPlotData data = lobe_data();
  const auto panels =
      distribution_slices(data, {0.0, degrees_to_radians(90.0)}, {degrees_to_radians(10.0)});
  REQUIRE(panels.size() == 2);
  REQUIRE(panels[0].curves.size() == 4);  // d and f for two azimuths
  REQUIRE(panels[1].curves.size() == 2);
  const PlotCurve& d = panels[0].curves[0];
  REQUIRE(d.markers);
  REQUIRE(d.label == "d, phi_h = 2.5 deg");
  REQUIRE(d.x.size() == 30);
  for (std::size_t i = 0; i < d.x.size(); ++i)
    REQUIRE(static_cast<bool>(d.valid[i]) == (d.x[i] < 60.0));
  REQUIRE(panels[1].curves[1].label == "f, theta_h = 10.5 deg");
  const DecodedPng png = decode_png(plot_lines_png(panels));
  REQUIRE(png.width == 2 * (80 + 420 + 190));
  REQUIRE(png.height == 70 + 280 + 70);
  // The first series colour appears (the curves were drawn).
  int blue = 0;
  for (std::size_t i = 0; i < png.pixels.size(); i += 3) {
    blue += png.pixels[i] == 31 && png.pixels[i + 1] == 120 && png.pixels[i + 2] == 181;
  }
  REQUIRE(blue > 50);
}

TEST_CASE("Comparison sheet: holes in the measured column only, difference statistic") {
  const AnisotropicWard ward(WardParameters{});
  const test::ThetaCutoffBrdf measured_brdf(ward, degrees_to_radians(75.0));
  RenderOptions options;
  options.size = 64;
  std::vector<ComparisonRow> rows;
  for (const double theta : {10.0, 60.0}) {
    const std::vector<DirectionalLight> lights = {directional_light_from_degrees(theta, 0.0)};
    rows.push_back({"light at theta " + std::to_string(static_cast<int>(theta)),
                    render_sphere(measured_brdf, lights, options),
                    render_sphere(ward, lights, options)});
  }
  REQUIRE(relative_rms_difference(rows[0].measured, rows[0].reconstructed) == Approx(0.0));
  RenderImage brighter = rows[0].reconstructed;
  for (auto& v : brighter.rgb) v *= 1.1f;
  REQUIRE(relative_rms_difference(rows[0].reconstructed, brighter) == Approx(0.1).epsilon(1e-5));

  const PlotStyle style;
  const DecodedPng png = decode_png(comparison_sheet_png(rows, {}, style));
  const int margin = 20, gap = 16, header = 56, label = 2 * style.font_size + 20;
  const int column = 180;  // minimum column width
  REQUIRE(png.width == 2 * margin + 3 * column + 2 * gap);
  REQUIRE(png.height == header + 2 * (label + 64 + gap) + margin);
  // Pixel (row 32, column 1) of the sphere lies at the limb: a hole in the measured render.
  const std::size_t limb = rows[0].measured.index(32, 1);
  REQUIRE(rows[0].measured.hole[limb]);
  const int y = header + label + 32;
  const int offset = (column - 64) / 2;  // renders sit centred in their columns
  const unsigned char* measured = png.at(margin + offset + 1, y);
  const unsigned char* reconstructed = png.at(margin + column + gap + offset + 1, y);
  REQUIRE(
      (measured[1] == 0 && (measured[0] == 255 || measured[0] == 0) && measured[0] == measured[2]));
  REQUIRE(!(reconstructed[0] == 255 && reconstructed[1] == 0 && reconstructed[2] == 255));
  REQUIRE_THROWS_AS(comparison_sheet_png({}), InvalidArgument);
}

TEST_CASE("Comparison sheet: a fit exact at the table's nodes is labelled so, the renders' "
          "difference as the table's interpolation") {
  // A 15 degree grid of a Ward lobe; the "fit" is the Ward lobe itself, exact at every node.
  WardParameters parameters;
  parameters.alpha_x = parameters.alpha_y = 0.15;
  const AnisotropicWard ward(parameters);
  const BrdfTable table = sample_table(ward, SynthGrid::regular(15.0, 75.0, 15.0));
  const TableInterpolator interpolated(table);
  RenderOptions options;
  options.size = 48;
  const std::vector<DirectionalLight> lights = {directional_light_from_degrees(10.0, 0.0)};
  ComparisonRow row{"near", render_sphere(interpolated, lights, options),
                    render_sphere(ward, lights, options), relative_rms_at_nodes(ward, table)};
  CHECK(row.node_relative_rms < 1e-12);
  // The renders differ by the interpolation between the 15 degree nodes, not by the fit.
  const double renders = relative_rms_difference(row.measured, row.reconstructed);
  CHECK(renders > 0.02);
  const std::string stats = comparison_row_stats(row);
  INFO(stats);
  CHECK(stats.find("fit vs table at its nodes 0.0%") != std::string::npos);
  CHECK(stats.find("interpolated between nodes") != std::string::npos);
  // Without the nodes' score the line still names what the renders' difference is.
  row.node_relative_rms = std::numeric_limits<double>::quiet_NaN();
  CHECK(comparison_row_stats(row).find("table interpolated between nodes vs fit") !=
        std::string::npos);
  // A fit off by 10 % at the nodes says so.
  const BrdfTable brighter = [&] {
    BrdfTable t = table;
    for (BrdfSample& s : t.samples)
      for (double& v : s.value) v /= 1.1;
    return t;
  }();
  CHECK(relative_rms_at_nodes(ward, brighter) == Approx(0.1).epsilon(1e-9));
}
