#pragma once
// What the VTU readers and writer share: the names of the arrays the file format gives a
// meaning (docs/file-format.md), a piece's file name, the ReferenceTets count, and VTK's error
// messages caught as text.
#include <vtkCommand.h>

#include <cstdint>
#include <filesystem>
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
