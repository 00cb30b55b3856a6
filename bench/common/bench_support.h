// Support shared by the bench programs: wall-clock medians of repeated runs, the machine
// description printed with every timing, peak memory, and a small Markdown table writer.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace brdfmap::bench {

/// Seconds on a steady clock since an arbitrary origin.
inline double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// Wall times of repeated runs of one piece of work.
struct Timing {
  std::vector<double> seconds;  ///< every run, in order
  double median() const;        ///< median of `seconds` (0 when empty)
  double minimum() const;
};

/// Runs `work` `repeats` times (at least once) and returns the wall times.
Timing time_repeated(int repeats, const std::function<void()>& work);

/// Machine description: nproc, CPU model (from /proc/cpuinfo), compiler and build type.
std::string machine_description();

/// Peak resident set size of this process so far, bytes (getrusage ru_maxrss).
double peak_rss_bytes();

/// Median of a list of values (0 for an empty list).
double median_of(std::vector<double> values);

/// Least-squares slope of log(y) against log(x): the growth exponent of y ~ x^k.
double growth_exponent(const std::vector<double>& x, const std::vector<double>& y);

/// A Markdown table assembled row by row.
class MarkdownTable {
 public:
  explicit MarkdownTable(std::vector<std::string> header) : header_(std::move(header)) {}
  void add_row(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  std::string str() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

/// printf-style formatting into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

/// Writes `text` to `path`; throws std::runtime_error naming the file on failure.
void write_text_file(const std::string& path, const std::string& text);

/// A CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break, quotes
/// doubled, a line break written as a space. Method names such as "B1 interpolation, theta
/// clamped" hold commas.
std::string csv_field(const std::string& text);

/// "met" or "MISSED".
inline const char* goal_word(bool met) { return met ? "**met**" : "**MISSED**"; }

}  // namespace brdfmap::bench
