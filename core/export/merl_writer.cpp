#include "export/merl_writer.h"

#include <cstdint>
#include <cstring>
#include <thread>
#include <vector>

#include "formats/little_endian.h"
#include "formats/merl_format.h"
#include "math/errors.h"

namespace brdfmap {

std::string merl_bytes(const BrdfFunction& brdf, const MerlWriteOptions& options) {
  if (options.azimuths < 1) throw InvalidArgument("merl: azimuths must be >= 1");
  if (options.threads < 1) throw InvalidArgument("merl: threads must be >= 1");
  std::string bytes(kMerlFileBytes, '\0');
  write_int32_le(kMerlThetaHBins, &bytes[0]);
  write_int32_le(kMerlThetaDBins, &bytes[4]);
  write_int32_le(kMerlPhiDBins, &bytes[8]);
  const int azimuths = options.average_azimuths ? options.azimuths : 1;
  // One theta_h row per task: rows are independent and write disjoint byte ranges.
  auto write_rows = [&](int first_row, int stride) {
    for (int i_theta_h = first_row; i_theta_h < kMerlThetaHBins; i_theta_h += stride) {
      const double warped = (i_theta_h + 0.5) / kMerlThetaHBins;
      const double theta_h = warped * warped * kHalfPi;
      for (int i_theta_d = 0; i_theta_d < kMerlThetaDBins; ++i_theta_d) {
        const double theta_d = (i_theta_d + 0.5) / kMerlThetaDBins * kHalfPi;
        for (int i_phi_d = 0; i_phi_d < kMerlPhiDBins; ++i_phi_d) {
          const double phi_d = (i_phi_d + 0.5) / kMerlPhiDBins * kPi;
          Rgb sum{0.0, 0.0, 0.0};
          for (int a = 0; a < azimuths; ++a) {
            Vec3 k1, k2;
            directions_from_half_difference(theta_h, kTwoPi * a / azimuths, theta_d, phi_d, k1, k2);
            if (k1.z <= 0.0 || k2.z <= 0.0) continue;
            const Rgb value = brdf.evaluate(k1, k2).value_or(Rgb{0.0, 0.0, 0.0});
            for (int c = 0; c < 3; ++c) sum[c] += value[c];
          }
          const std::size_t cell = static_cast<std::size_t>(i_phi_d) +
                                   kMerlPhiDBins * (static_cast<std::size_t>(i_theta_d) +
                                                    kMerlThetaDBins * static_cast<std::size_t>(i_theta_h));
          for (std::size_t c = 0; c < 3; ++c) {
            write_float64_le(sum[c] / azimuths / kMerlChannelScale[c], &bytes[12 + (c * kMerlCells + cell) * 8]);
          }
        }
      }
    }
  };
  std::vector<std::thread> workers;
  for (int t = 1; t < options.threads; ++t) workers.emplace_back(write_rows, t, options.threads);
  write_rows(0, options.threads);
  for (auto& worker : workers) worker.join();
  return bytes;
}

}  // namespace brdfmap
