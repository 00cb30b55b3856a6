// Placeholder translation unit until the image layer lands.
namespace brdfmap {}
