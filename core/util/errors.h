#pragma once
// Errors a user can cause carry where they happened and what to do; the CLI
// maps them to exit codes (3 invalid input, 2 usage/case file) and never
// prints a stack trace for them. Internal invariant violations are bugs and
// are asserted instead.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace urbanvoro {

/// A file that cannot be read as a surface (missing, empty, not a mesh file,
/// parse error, truncated, NaN coordinate, face index out of range, ...).
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::uint64_t line, std::string what, std::uint64_t byte_offset = 0)
      : std::runtime_error(format(file, line, byte_offset, what)),
        file_(std::move(file)),
        line_(line),
        byte_offset_(byte_offset),
        reason_(std::move(what)) {}
  const std::string& file() const { return file_; }
  std::uint64_t line() const { return line_; }  // 0 when not line-based
  std::uint64_t byte_offset() const { return byte_offset_; }
  const std::string& reason() const { return reason_; }

 private:
  static std::string format(const std::string& file, std::uint64_t line, std::uint64_t byte,
                            const std::string& what) {
    std::string where = file;
    if (line > 0)
      where += ":" + std::to_string(line);
    else if (byte > 0)
      where += " (byte " + std::to_string(byte) + ")";
    return where + ": " + what;
  }
  std::string file_;
  std::uint64_t line_;
  std::uint64_t byte_offset_;
  std::string reason_;
};

/// A case file (JSON) or parameter that is wrong; names the JSON path.
class CaseError : public std::runtime_error {
 public:
  CaseError(std::string json_path, const std::string& what)
      : CaseError(std::string(), 0, 0, std::move(json_path), what) {}
  /// With the case file and, for syntax errors, the line and column
  /// (1-based; 0 when unknown): "case.json:3:7: what" or
  /// "case.json: /refinement/lipschitz: what".
  CaseError(std::string file, std::uint64_t line, std::uint64_t column, std::string json_path,
            const std::string& what)
      : std::runtime_error(format(file, line, column, json_path, what)),
        json_path_(std::move(json_path)),
        file_(std::move(file)),
        line_(line),
        column_(column),
        reason_(what) {}
  const std::string& json_path() const { return json_path_; }
  const std::string& file() const { return file_; }  // empty when parsed from memory
  std::uint64_t line() const { return line_; }       // 0 unless a syntax error
  std::uint64_t column() const { return column_; }
  const std::string& reason() const { return reason_; }  // the message without location

 private:
  static std::string format(const std::string& file, std::uint64_t line, std::uint64_t column,
                            const std::string& json_path, const std::string& what) {
    std::string where = file;
    if (line > 0) {
      where += file.empty() ? "line " + std::to_string(line) + ", column " + std::to_string(column)
                            : ":" + std::to_string(line) + ":" + std::to_string(column);
    }
    if (!json_path.empty()) where += (where.empty() ? "" : ": ") + json_path;
    return where.empty() ? what : where + ": " + what;
  }
  std::string json_path_;
  std::string file_;
  std::uint64_t line_;
  std::uint64_t column_;
  std::string reason_;
};

/// Cooperative cancellation for long work (GUI cancel button, Ctrl-C).
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

}  // namespace urbanvoro
