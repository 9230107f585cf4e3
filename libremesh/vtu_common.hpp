#pragma once
// What the VTU readers and writer share: the names of the arrays the file format gives a
// meaning (docs/file-format.md), a piece's file name, the ReferenceTets count, VTK's error
// messages caught as text, and what our own XML head parsers (the layout check, the streamed
// reader) read from an element: attributes, counts, value types.
#include <vtkCommand.h>
#include <vtkType.h>

#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "error.hpp"

namespace remesh {

inline constexpr const char* kPointIds = "GlobalPointIds";
inline constexpr const char* kCellIds = "GlobalCellIds";
inline constexpr const char* kPatch = "Patch";
// What other writers call the patch array, in the order they are looked for.
inline constexpr const char* kPatchAliases[] = {"Patch", "gmsh:physical", "medit:ref", "CellEntityIds"};
inline constexpr const char* kHistory = "RemeshHistory";
inline constexpr const char* kPatchNames = "PatchNames";
inline constexpr const char* kReferenceTets = "ReferenceTets";

// NAME_<piece>.vtu for NAME.pvtu.
inline std::string piece_name(const std::filesystem::path& pvtu, int piece) {
  return pvtu.stem().string() + "_" + std::to_string(piece) + ".vtu";
}

// The ReferenceTets field data: one positive count, or none (0).
inline std::int64_t parse_reference_tets(const std::vector<std::string>& text, const std::string& file) {
  if (text.empty()) return 0;
  std::size_t end = 0;
  long long value = 0;
  try {
    value = std::stoll(text.front(), &end);
  } catch (const std::exception&) {
    end = 0;
  }
  if (text.size() != 1 || end != text.front().size() || value <= 0)
    throw Error(file + ": field data " + kReferenceTets + " is not one positive tet count");
  return value;
}

// The value of attribute `name` in an XML element's text, if it has one.
inline std::optional<std::string> xml_attribute(const std::string& element, const std::string& name) {
  for (std::size_t at = element.find(name + "=\""); at != std::string::npos; at = element.find(name + "=\"", at + 1)) {
    if (at == 0 || !std::isspace(static_cast<unsigned char>(element[at - 1]))) continue;
    const auto start = at + name.size() + 2;
    const auto end = element.find('"', start);
    if (end == std::string::npos) return std::nullopt;
    return element.substr(start, end - start);
  }
  return std::nullopt;
}

// An attribute's value as a count: decimal digits only, within 64 bits.
inline std::optional<std::uint64_t> xml_count(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const auto value = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || text[0] == '-' || errno == ERANGE) return std::nullopt;
  return static_cast<std::uint64_t>(value);
}

// The numeric value types of VTK's XML format.
struct XmlType {
  const char* name;
  int vtk_type;
  std::size_t width;
  bool integral;
};
inline constexpr XmlType kXmlTypes[] = {
    {"Int8", VTK_TYPE_INT8, 1, true},        {"UInt8", VTK_TYPE_UINT8, 1, true},
    {"Int16", VTK_TYPE_INT16, 2, true},      {"UInt16", VTK_TYPE_UINT16, 2, true},
    {"Int32", VTK_TYPE_INT32, 4, true},      {"UInt32", VTK_TYPE_UINT32, 4, true},
    {"Int64", VTK_TYPE_INT64, 8, true},      {"UInt64", VTK_TYPE_UINT64, 8, true},
    {"Float32", VTK_TYPE_FLOAT32, 4, false}, {"Float64", VTK_TYPE_FLOAT64, 8, false},
};
// The type an XML type name names, or null ("String", or not a type).
inline const XmlType* xml_type(const std::string& name) {
  for (const auto& t : kXmlTypes)
    if (name == t.name) return &t;
  return nullptr;
}

inline std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

// Collects what a VTK object reports, instead of letting it print and carry on.
class ErrorObserver : public vtkCommand {
 public:
  static ErrorObserver* New() { return new ErrorObserver; }  // VTK's factory idiom
  void Execute(vtkObject*, unsigned long, void* data) override {
    if (!message.empty() || !data) return;
    // VTK prefixes "ERROR: In <source file>, line N\n<class> (<address>): ": keep what follows.
    message = static_cast<const char*>(data);
    const auto after = message.find("): ");
    if (after != std::string::npos) message = message.substr(after + 3);
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  }
  std::string message;
};

}  // namespace remesh
