// How the value columns of a table file become the R, G, B channels of a BrdfTable.
#pragma once

#include <string>
#include <string_view>

namespace brdfmap {

/// Names (to_string / parse_channel_mode): auto, spectral, as-is.
enum class ChannelMode {
  /// Columns named by wavelength (465nm, ...) are spectral; otherwise 1 column is one channel
  /// and 3 columns are R, G, B in file order. The default.
  automatic,
  /// Every value column must be named by wavelength; they map to linear sRGB
  /// (formats/spectral_to_rgb.h).
  spectral,
  /// 1 or 3 value columns taken in file order as one channel or R, G, B, whatever their names
  /// (the behaviour before spectral columns were recognised).
  as_is,
};

std::string to_string(ChannelMode mode);

/// Parses a mode name ("as_is" is accepted for "as-is"). Throws InvalidArgument listing them.
ChannelMode parse_channel_mode(std::string_view name);

}  // namespace brdfmap
