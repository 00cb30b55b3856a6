# Sources of core/render, listed explicitly. Paths relative to core/.
list(APPEND BRDFMAP_CORE_SOURCES
  render/scene_light.cpp
  render/sphere_frame.cpp
  render/sphere_renderer.cpp
  render/environment_lights.cpp
  render/distribution_view.cpp
)
