#pragma once
// A small JSON value for the --stats files: numbers, strings, arrays and objects whose keys
// keep their insertion order, so the files diff well between runs.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace remesh {

class Json {
 public:
  Json() : value_(Object{}) {}
  Json(double v) : value_(v) {}
  Json(std::int64_t v) : value_(v) {}
  Json(int v) : value_(static_cast<std::int64_t>(v)) {}
  Json(std::size_t v) : value_(static_cast<std::int64_t>(v)) {}
  Json(bool v) : value_(v) {}
  Json(std::string v) : value_(std::move(v)) {}
  Json(const char* v) : value_(std::string(v)) {}
  template <class T>
  Json(const std::vector<T>& items) : value_(Array{}) {
    for (const auto& item : items) std::get<Array>(value_).push_back(Json(item));
  }

  // Object member, added if missing.
  Json& operator[](const std::string& key);
  std::string dump(int indent = 0) const;

 private:
  using Object = std::vector<std::pair<std::string, Json>>;
  using Array = std::vector<Json>;
  std::variant<double, std::int64_t, bool, std::string, Array, Object> value_;
};

// Writes text to a file through a temporary name and a rename.
void write_file_atomically(const std::filesystem::path& file, const std::string& text);

// The hidden name beside `file` it is written under before it is moved into place; `tag` (a
// pid, the same on every rank of a run) keeps two runs from sharing one.
std::filesystem::path temporary_beside(const std::filesystem::path& file, const std::string& tag);

// Renames `from` to `to`, or throws an Error naming `to`.
void move_into_place(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace remesh
