// Placeholder translation unit; replaced by the real table_json implementation.
namespace brdfmap {}
