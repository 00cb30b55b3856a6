# Sources of core/formats, listed explicitly. Paths relative to core/.
list(APPEND BRDFMAP_CORE_SOURCES
  formats/number_text.cpp
  formats/file_bytes.cpp
  formats/pointer_file.cpp
  formats/channel_mode.cpp
  formats/spectral_to_rgb.cpp
  formats/table_format.cpp
  formats/csv_format.cpp
  formats/utia_format.cpp
  formats/merl_format.cpp
  formats/astm_format.cpp
  formats/tensor_file.cpp
  formats/rgl_warp.cpp
  formats/rgl_format.cpp
  formats/read_any_table.cpp
  formats/write_any_table.cpp
  formats/direction_csv.cpp
)
