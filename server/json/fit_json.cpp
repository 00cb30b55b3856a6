// Placeholder translation unit; replaced by the real fit_json implementation.
namespace brdfmap {}
