// Placeholder translation unit; replaced by the real table_io implementation.
namespace brdfmap {}
