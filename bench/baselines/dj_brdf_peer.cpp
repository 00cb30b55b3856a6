#include "baselines/dj_brdf_peer.h"

#define DJ_BRDF_IMPLEMENTATION 1
// dj_brdf reports each precomputation step on stdout; the bench's output is its report.
#define DJB_LOG(format, ...) ((void)0)
#include "dj_brdf.h"

#include <cmath>
#include <stdexcept>

#include "baselines/interpolation_baseline.h"

namespace brdfmap::bench {

namespace {

/// The measured table as dj_brdf's BRDF interface. Both use the normal +z, i (k1) towards the
/// light and o (k2) towards the viewer (dj_brdf.h, "QUICK NOTES" 3), so directions pass as they
/// are.
class TableAsDjBrdf : public djb::brdf {
 public:
  explicit TableAsDjBrdf(std::shared_ptr<const BrdfFunction> table) : table_(std::move(table)) {}

  djb::vec3 eval(const djb::vec3& i, const djb::vec3& o, const void* = nullptr) const override {
    const std::optional<Rgb> value = table_->evaluate(Vec3{i.x, i.y, i.z}, Vec3{o.x, o.y, o.z});
    // No value (below the horizon): dj_brdf reads it as black.
    if (!value) return djb::vec3(0);
    return djb::vec3(static_cast<djb::float_t>((*value)[0]),
                     static_cast<djb::float_t>((*value)[1]),
                     static_cast<djb::float_t>((*value)[2]));
  }

 private:
  std::shared_ptr<const BrdfFunction> table_;
};

/// dj_brdf's fitted model as a brdfmap BrdfFunction.
class DjTabularBrdf : public BrdfFunction {
 public:
  explicit DjTabularBrdf(std::unique_ptr<djb::tabular_anisotropic> model)
      : model_(std::move(model)) {}

  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override {
    if (k1.z <= 0.0 || k2.z <= 0.0) return Rgb{0.0, 0.0, 0.0};
    const djb::vec3 value =
        model_->eval(djb::vec3(static_cast<djb::float_t>(k1.x), static_cast<djb::float_t>(k1.y),
                               static_cast<djb::float_t>(k1.z)),
                     djb::vec3(static_cast<djb::float_t>(k2.x), static_cast<djb::float_t>(k2.y),
                               static_cast<djb::float_t>(k2.z)));
    // BrdfFunction never returns NaN or Inf: dj_brdf's rare non-finite values count as 0.
    auto clean = [](double v) { return std::isfinite(v) ? v : 0.0; };
    return Rgb{clean(value.x), clean(value.y), clean(value.z)};
  }

 private:
  std::unique_ptr<djb::tabular_anisotropic> model_;
};

}  // namespace

std::shared_ptr<const BrdfFunction> fit_dj_brdf_tabular(const BrdfTable& table, int elevation_res,
                                                        int azimuthal_res) {
  std::string why;
  std::shared_ptr<const BrdfFunction> interpolated = make_interpolation_baseline(table, &why);
  if (!interpolated) throw std::runtime_error("dj_brdf peer: no interpolation of the table: " + why);
  const TableAsDjBrdf input(std::move(interpolated));
  return std::make_shared<DjTabularBrdf>(
      std::make_unique<djb::tabular_anisotropic>(input, elevation_res, azimuthal_res));
}

}  // namespace brdfmap::bench
