#include "vtu_layout.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "error.hpp"
#include "vtu_common.hpp"

namespace fs = std::filesystem;

namespace remesh {

namespace {

// The value of attribute `name` in the XML element text `element`, or "".
std::string attribute(const std::string& element, const std::string& name) {
  return xml_attribute(element, name).value_or("");
}

// One piece's XML head and its appended blocks, read and checked step by step.
class AppendedLayout {
 public:
  explicit AppendedLayout(const fs::path& file) : file_(file), in_(file, std::ios::binary) {}

  void check() {
    read_head();
    check_root();
    if (appended_at_ == std::string::npos) return;  // no appended data: inline arrays, VTK checks those
    const std::string appended = head_.substr(appended_at_, head_.find('>', appended_at_) - appended_at_);
    if (attribute(appended, "encoding") != "raw") return;  // base64: VTK decodes and checks it
    const auto underscore = head_.find('_', appended_at_);
    if (underscore == std::string::npos) fail("appended data without its '_' start");
    data_start_ = underscore + 1;
    declared_arrays();
    check_blocks();
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const { throw Error(file_.string() + ": " + problem); }

  // The file up to the start of its appended data (all of it if there is none).
  void read_head() {
    const std::string marker = "<AppendedData";
    for (std::vector<char> chunk(1 << 16); in_ && appended_at_ == std::string::npos;) {
      in_.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
      head_.append(chunk.data(), static_cast<std::size_t>(in_.gcount()));
      const auto from = head_.size() > chunk.size() + marker.size() ? head_.size() - chunk.size() - marker.size() : 0;
      appended_at_ = head_.find(marker, from);
    }
  }

  // The VTKFile element: a little-endian file, a known header type.
  void check_root() {
    const auto root = head_.find("<VTKFile");
    if (root == std::string::npos) fail("not a VTK XML file (no VTKFile element)");
    const std::string vtkfile = head_.substr(root, head_.find('>', root) - root);
    if (const auto order = attribute(vtkfile, "byte_order"); !order.empty() && order != "LittleEndian")
      fail("byte_order \"" + order + "\" is not supported (little-endian files only)");
    header_type_ = attribute(vtkfile, "header_type");
    if (!header_type_.empty() && header_type_ != "UInt32" && header_type_ != "UInt64")
      fail("unknown header_type \"" + header_type_ + "\"");
    header_bytes_ = header_type_ == "UInt64" ? 8 : 4;
    compressed_ = !attribute(vtkfile, "compressor").empty();
  }

  std::uint64_t count(const std::string& text, const char* what) const {
    const auto value = xml_count(text);
    if (!value) fail(std::string(what) + " \"" + text + "\" is not a count");
    return *value;
  }

  // Every appended array's offset, and the bytes it must hold where the header says how many
  // values it has (points and point arrays: NumberOfPoints tuples; cell arrays, cell offsets
  // and types: NumberOfCells; field data: NumberOfTuples): an offset pointing at another
  // array's block (a damaged header) is caught here, not by VTK reading past a buffer.
  void declared_arrays() {
    std::uint64_t points = 0, cells = 0;
    std::string section;
    for (auto at = head_.find('<'); at < appended_at_; at = head_.find('<', at + 1)) {
      const std::string element = head_.substr(at, head_.find('>', at) - at);
      const std::string tag = element.substr(1, element.find_first_of(" />\n\t", 1) - 1);
      if (tag == "Piece") {
        points = count(attribute(element, "NumberOfPoints"), "NumberOfPoints");
        cells = count(attribute(element, "NumberOfCells"), "NumberOfCells");
      } else if (tag == "Points" || tag == "PointData" || tag == "CellData" || tag == "Cells" || tag == "FieldData") {
        section = tag;
      } else if ((tag == "DataArray" || tag == "Array") && !attribute(element, "offset").empty()) {
        const auto offset = count(attribute(element, "offset"), "offset");
        offsets_.push_back(offset);
        const XmlType* type = xml_type(attribute(element, "type"));
        const std::string components = attribute(element, "NumberOfComponents");
        const std::uint64_t per_tuple = components.empty() ? 1 : count(components, "NumberOfComponents");
        const std::string name = attribute(element, "Name");
        std::uint64_t tuples = 0;
        bool known = type != nullptr;
        if (section == "Points" || section == "PointData")
          tuples = points;
        else if (section == "CellData" || (section == "Cells" && name != "connectivity"))
          tuples = cells;
        else if (section == "FieldData" && !attribute(element, "NumberOfTuples").empty())
          tuples = count(attribute(element, "NumberOfTuples"), "NumberOfTuples");
        else
          known = false;
        if (known) expected_bytes_[offset] = tuples * per_tuple * type->width;
      }
    }
    std::sort(offsets_.begin(), offsets_.end());
    offsets_.erase(std::unique(offsets_.begin(), offsets_.end()), offsets_.end());
  }

  std::uint64_t header_at(std::uint64_t at) {
    if (at + header_bytes_ > file_size_) fail("appended data ends inside a block header (truncated)");
    in_.seekg(static_cast<std::streamoff>(at));
    std::uint64_t value = 0;
    in_.read(reinterpret_cast<char*>(&value), static_cast<std::streamsize>(header_bytes_));
    return value;
  }

  // The end of the block at `begin`, and the bytes of its values (uncompressed).
  std::pair<std::uint64_t, std::uint64_t> block(std::size_t k, std::uint64_t begin) {
    if (!compressed_) {
      const std::uint64_t bytes = header_at(begin);
      return {begin + header_bytes_ + bytes, bytes};
    }
    const std::uint64_t blocks = header_at(begin);
    if (blocks > file_size_)
      fail("appended block " + std::to_string(k) + " claims " + std::to_string(blocks) + " compressed blocks");
    const std::uint64_t block_size = header_at(begin + header_bytes_), last = header_at(begin + 2 * header_bytes_);
    const std::uint64_t bytes = blocks == 0 ? 0 : (blocks - 1) * block_size + (last == 0 ? block_size : last);
    std::uint64_t end = begin + header_bytes_ * (3 + blocks);
    for (std::uint64_t b = 0; b < blocks && end <= file_size_; ++b) end += header_at(begin + header_bytes_ * (3 + b));
    return {end, bytes};
  }

  // Every block inside the file, holding what its array declares, and followed by the next.
  void check_blocks() {
    in_.clear();
    in_.seekg(0, std::ios::end);
    file_size_ = static_cast<std::uint64_t>(in_.tellg());
    for (std::size_t k = 0; k < offsets_.size(); ++k) {
      const std::uint64_t begin = data_start_ + offsets_[k];
      const auto [end, bytes] = block(k, begin);
      if (const auto it = expected_bytes_.find(offsets_[k]); it != expected_bytes_.end() && it->second != bytes)
        fail("the appended array at offset " + std::to_string(offsets_[k]) + " holds " + std::to_string(bytes) +
             " bytes where its header says " + std::to_string(it->second));
      const std::uint64_t next = k + 1 < offsets_.size() ? data_start_ + offsets_[k + 1] : end;
      if (end > file_size_ || end < begin)
        fail("appended block " + std::to_string(k) +
             " runs past the end of the file (truncated, or a header_type or byte_order that does not match the data)");
      if (end != next)
        fail("appended blocks do not follow each other as header_type " +
             (header_type_.empty() ? std::string("UInt32") : header_type_) + " says (a damaged header?)");
    }
  }

  const fs::path& file_;
  std::ifstream in_;
  std::string head_;
  std::size_t appended_at_ = std::string::npos;
  std::string header_type_;
  std::uint64_t header_bytes_ = 4, data_start_ = 0, file_size_ = 0;
  bool compressed_ = false;
  std::vector<std::uint64_t> offsets_;
  std::map<std::uint64_t, std::uint64_t> expected_bytes_;
};

}  // namespace

void check_appended_layout(const fs::path& file) { AppendedLayout(file).check(); }

}  // namespace remesh
