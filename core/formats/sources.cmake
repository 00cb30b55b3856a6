# Sources of core/formats, listed explicitly. Paths relative to core/.
list(APPEND BRDFMAP_CORE_SOURCES
)
