#include "formats/read_any_table.h"

#include <cmath>
#include <sstream>

#include "formats/astm_format.h"
#include "formats/csv_format.h"
#include "formats/file_bytes.h"
#include "formats/merl_format.h"
#include "formats/pointer_file.h"
#include "formats/rgl_format.h"
#include "math/conventions.h"
#include "math/errors.h"
#include "table/horizon_taper.h"
#include "table/table_isotropy.h"

namespace brdfmap {

namespace {

BrdfTable read_in_format(std::string_view data, const std::string& source_name,
                         TableFormat format, const ReadOptions& options, JsonTableReader json) {
  if (options.channels == ChannelMode::spectral && format != TableFormat::astm) {
    throw InvalidArgument("channel mode spectral applies to ASTM files (their VARS line names "
                          "the value columns by wavelength); " + source_name + " is " +
                          to_string(format));
  }
  switch (format) {
    case TableFormat::csv:
      return read_csv_table(data, source_name);
    case TableFormat::json:
      if (!json) {
        throw InvalidArgument(source_name + " is a JSON table; this reader was given no JSON "
                              "parser (read it through the JSON layer)");
      }
      return json(data, source_name);
    case TableFormat::utia:
      return read_utia_table(data, source_name, options.utia_encoding);
    case TableFormat::merl:
      return read_merl_table(data, source_name);
    case TableFormat::astm:
      return read_astm_table(data, source_name, options.channels);
    case TableFormat::rgl:
      return read_rgl_table(data, source_name);
  }
  throw InvalidArgument("read_any_table: unknown table format");
}

/// Marks the samples with theta_i or theta_o above `limit` (degrees) missing; returns how many.
std::size_t cut_above(BrdfTable& table, double limit) {
  if (!std::isfinite(limit) || limit <= 0.0 || limit > 90.0) {
    throw InvalidArgument("theta max must be in (0, 90] degrees");
  }
  // A hair above the limit, so samples exactly on it (75 deg read from radians) stay.
  const double theta_max = degrees_to_radians(limit) + 1e-9;
  std::size_t cut = 0;
  for (BrdfSample& s : table.samples) {
    if (s.missing || (s.theta_i <= theta_max && s.theta_o <= theta_max)) continue;
    s.missing = true;
    s.value = {NAN, NAN, NAN};
    ++cut;
  }
  std::ostringstream text;
  text << limit;
  table.metadata["theta_max_deg"] = text.str();
  table.metadata["theta_max_cut"] = std::to_string(cut);
  return cut;
}

}  // namespace

BrdfTable read_any_table(std::string_view data, const std::string& source_name,
                         const ReadOptions& options, JsonTableReader json) {
  // Why here as well as in the readers: a pointer given with --format json or detected by
  // extension should be named as such by every path.
  reject_pointer_file(data, source_name);
  const TableFormat format =
      options.format ? *options.format : detect_table_format(data, source_name);
  BrdfTable table = read_in_format(data, source_name, format, options, json);
  if (options.theta_max_deg) {
    cut_above(table, *options.theta_max_deg);
  } else if (options.detect_horizon_taper) {
    if (const std::optional<HorizonTaper> taper = detect_horizon_taper(table)) {
      const std::size_t cut = cut_above(table, taper->start_deg);
      std::ostringstream note;
      note << "the values fall to 0 towards the horizon above " << taper->start_deg << " deg in " << taper->tapered
           << " of " << taper->scans << " scans (an instrument's taper, not reflectance): the " << cut
           << " samples above " << taper->start_deg << " deg are read as missing (a theta max of 90 keeps them)";
      table.metadata["horizon_taper"] = note.str();
    }
  }
  mark_isotropy(table, options.isotropic);
  return table;
}

BrdfTable read_any_table_file(const std::string& path, const ReadOptions& options,
                              JsonTableReader json) {
  return read_any_table(read_file_bytes(path), path, options, json);
}

}  // namespace brdfmap
