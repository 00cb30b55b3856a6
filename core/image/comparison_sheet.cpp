// The comparison sheet of plots.h: measured | reconstructed | difference per light set.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "image/oiio_output.h"
#include "image/plot_canvas.h"
#include "image/plots.h"
#include "math/conventions.h"
#include "math/errors.h"

namespace brdfmap {

using image_detail::Align;
using image_detail::Canvas;

std::vector<unsigned char> oiio::comparison_sheet_png(const std::vector<ComparisonRow>& rows,
                                                      const PngOptions& png,
                                                      const PlotStyle& style) {
  style.validate();
  png.validate();
  if (rows.empty()) throw InvalidArgument("comparison sheet: expected at least one row");
  int size = 0;
  for (const auto& row : rows) {
    if (row.measured.size != row.reconstructed.size || row.measured.size < 1) {
      throw InvalidArgument("comparison sheet row '" + row.label +
                            "': measured and reconstructed renders must have the same size");
    }
    size = std::max(size, row.measured.size);
  }
  const int margin = 20, gap = 16, header = 56, label_height = 2 * style.font_size + 20;
  const int row_height = label_height + size + gap;
  // Columns are at least 180 pixels wide so titles and labels fit; renders sit centred.
  const int column = std::max(size, 180);
  Canvas canvas(2 * margin + 3 * column + 2 * gap,
                header + static_cast<int>(rows.size()) * row_height + margin, image_detail::kWhite,
                style.font);
  const char* titles[3] = {"measured (eq. 22)", "reconstructed (fit)", "|difference|"};
  for (int k = 0; k < 3; ++k) {
    canvas.text(margin + k * (column + gap) + column / 2, header - 12, titles[k], style.font_size,
                image_detail::kBlack, Align::centre, Align::end);
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const ComparisonRow& row = rows[r];
    RenderImage difference = row.measured;
    for (std::size_t i = 0; i < difference.on_sphere.size(); ++i) {
      // The difference is undefined where either render has no value.
      difference.hole[i] = row.measured.hole[i] || row.reconstructed.hole[i];
      for (int c = 0; c < 3; ++c) {
        difference.rgb[3 * i + c] =
            std::fabs(row.measured.rgb[3 * i + c] - row.reconstructed.rgb[3 * i + c]);
      }
    }
    const int y = header + static_cast<int>(r) * row_height;
    const std::string stats = comparison_row_stats(row);
    canvas.text(margin, y + 4, row.label, style.font_size - 1, image_detail::kBlack, Align::start,
                Align::start);
    canvas.text(margin, y + 8 + style.font_size, stats, style.font_size - 3, image_detail::kBlack,
                Align::start, Align::start);
    const RenderImage* images[3] = {&row.measured, &row.reconstructed, &difference};
    for (int k = 0; k < 3; ++k) {
      canvas.paste(image_detail::render_to_display(*images[k], png),
                   margin + k * (column + gap) + (column - images[k]->size) / 2, y + label_height);
    }
  }
  char footer[96];
  std::snprintf(footer, sizeof footer, "exposure %+.1f EV; magenta/black checkerboard = hole",
                png.exposure_ev);
  canvas.text(canvas.width() - margin, canvas.height() - 4, footer, style.font_size - 3,
              image_detail::kGrey, Align::end, Align::end);
  return canvas.encode_png();
}

}  // namespace brdfmap
