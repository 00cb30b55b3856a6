#include "formats/pointer_file.h"

#include <algorithm>

#include "formats/number_text.h"
#include "math/errors.h"

namespace brdfmap {
namespace {

constexpr std::string_view kLfsPrefix = "version https://git-lfs";

}  // namespace

void reject_pointer_file(std::string_view data, const std::string& source_name) {
  const std::string_view text = skip_byte_order_mark(data);
  if (text.substr(0, kLfsPrefix.size()) != kLfsPrefix) return;
  // The size line says how large the real file is; quote it when it is there (a pointer is
  // three short lines, so the scan is bounded by the first few hundred bytes).
  std::string size;
  LineReader lines(text.substr(0, std::min<std::size_t>(text.size(), 1024)));
  while (auto line = lines.next()) {
    const std::string_view l = trim(*line);
    if (l.substr(0, 5) == "size ") size = excerpt(trim(l.substr(5)), 20);
  }
  throw FormatError(source_name + ": line 1: this is a Git LFS pointer file (" +
                    std::to_string(data.size()) + " bytes of text" +
                    (size.empty() ? std::string() : ", standing for " + size + " bytes") +
                    "), not the table itself: fetch the content with 'git lfs pull' (or download "
                    "the file directly) and read that");
}

}  // namespace brdfmap
