# cmake -DINPUT=FILE -DOUTPUT=HEADER -DSYMBOL=NAME -P embed_text.cmake
# Writes HEADER with `inline constexpr unsigned char NAME[]` (the bytes of FILE, not
# NUL-terminated) and `inline constexpr std::size_t NAME_size`, so the file is part of the
# binary and needs no install location. Hex bytes rather than a raw string: any content works.
file(READ "${INPUT}" content HEX)
string(LENGTH "${content}" hex_length)
math(EXPR size "${hex_length} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${content}")
file(WRITE "${OUTPUT}.tmp"
  "// Generated from ${INPUT} by embed_text.cmake; do not edit.\n"
  "#pragma once\n#include <cstddef>\n"
  "inline constexpr unsigned char ${SYMBOL}[] = {\n  ${bytes}\n};\n"
  "inline constexpr std::size_t ${SYMBOL}_size = ${size};\n")
# Only a changed header is rewritten, so its users are not rebuilt for nothing.
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
