#include "json.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "error.hpp"

namespace remesh {

Json& Json::operator[](const std::string& key) {
  if (!std::holds_alternative<Object>(value_)) value_ = Object{};
  auto& object = std::get<Object>(value_);
  for (auto& [k, v] : object)
    if (k == key) return v;
  object.emplace_back(key, Json());
  return object.back().second;
}

namespace {
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
      out += buffer;
    } else {
      out += c;
    }
  }
  out += '"';
  return out;
}
}  // namespace

std::string Json::dump(int indent) const {
  const std::string pad(static_cast<std::size_t>(indent + 2), ' '), end_pad(static_cast<std::size_t>(indent), ' ');
  std::ostringstream s;
  if (const auto* d = std::get_if<double>(&value_)) {
    if (std::isfinite(*d)) {
      s.precision(10);
      s << *d;
    } else {
      s << "null";  // JSON has no infinity: an inverted tet's sliver value, for instance
    }
  } else if (const auto* i = std::get_if<std::int64_t>(&value_)) {
    s << *i;
  } else if (const auto* b = std::get_if<bool>(&value_)) {
    s << (*b ? "true" : "false");
  } else if (const auto* str = std::get_if<std::string>(&value_)) {
    s << quoted(*str);
  } else if (const auto* array = std::get_if<Array>(&value_)) {
    s << "[";
    for (std::size_t k = 0; k < array->size(); ++k) s << (k ? ", " : "") << (*array)[k].dump(indent + 2);
    s << "]";
  } else {
    const auto& object = std::get<Object>(value_);
    if (object.empty()) return "{}";
    s << "{\n";
    for (std::size_t k = 0; k < object.size(); ++k)
      s << pad << quoted(object[k].first) << ": " << object[k].second.dump(indent + 2)
        << (k + 1 < object.size() ? ",\n" : "\n");
    s << end_pad << "}";
  }
  return s.str();
}

std::filesystem::path temporary_beside(const std::filesystem::path& file, const std::string& tag) {
  return file.parent_path() / ("." + file.filename().string() + "." + tag + ".tmp");
}

void move_into_place(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::error_code ec;
  std::filesystem::rename(from, to, ec);
  if (ec) throw Error(to.string() + ": cannot move into place: " + ec.message());
}

void write_file_atomically(const std::filesystem::path& file, const std::string& text) {
  const auto tmp = temporary_beside(file, std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.flush();
    if (!out) throw Error(file.string() + ": cannot write");
  }
  move_into_place(tmp, file);
}

}  // namespace remesh
