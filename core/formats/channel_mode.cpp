#include "formats/channel_mode.h"

#include "math/errors.h"

namespace brdfmap {

std::string to_string(ChannelMode mode) {
  switch (mode) {
    case ChannelMode::automatic:
      return "auto";
    case ChannelMode::spectral:
      return "spectral";
    case ChannelMode::as_is:
      return "as-is";
  }
  return "unknown";
}

ChannelMode parse_channel_mode(std::string_view name) {
  if (name == "auto") return ChannelMode::automatic;
  if (name == "spectral") return ChannelMode::spectral;
  if (name == "as-is" || name == "as_is") return ChannelMode::as_is;
  throw InvalidArgument("channel mode '" + std::string(name) +
                        "': expected one of auto, spectral, as-is");
}

}  // namespace brdfmap
