#include "vtu_stream.hpp"

#include <vtkCellType.h>
#include <vtkType.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "error.hpp"
#include "vtu_common.hpp"

namespace fs = std::filesystem;

namespace remesh {

namespace {

static_assert(std::endian::native == std::endian::little, "the reader copies little-endian values as they are");

enum class Encoding { Ascii, Base64, Raw };

// One DataArray (or field data Array) as the XML head declares it.
struct ArrayHead {
  std::string name, section;      // section: Points, Cells, PointData, CellData or FieldData
  std::string type_name;          // the XML type: "Float64", "String", ...
  const XmlType* type = nullptr;  // null for strings and unknown types
  int components = 1;
  Encoding encoding = Encoding::Ascii;
  std::uint64_t position = 0;  // where its data starts in the file
  bool empty = false;          // a self-closing inline element
};

struct Head {
  std::string type, byte_order, compressor;
  bool wide_headers = false;  // UInt64 block headers
  int pieces = 0;
  std::uint64_t points = 0, cells = 0;
  std::vector<ArrayHead> arrays;

  const ArrayHead* find(const std::string& section, const std::string& name) const {
    for (const auto& a : arrays)
      if (a.section == section && (name.empty() || a.name == name)) return &a;
    return nullptr;
  }
};

// Buffered reading of a file from any offset.
class Cursor {
 public:
  Cursor(const fs::path& file, std::uint64_t at) : in_(file, std::ios::binary), at_(at) {
    if (!in_) throw Error(file.string() + ": cannot open (missing or unreadable)");
    in_.seekg(static_cast<std::streamoff>(at));
  }
  int get() {
    if (next_ == end_ && !refill()) return -1;
    return static_cast<unsigned char>(buffer_[next_++]);
  }
  int peek() {
    if (next_ == end_ && !refill()) return -1;
    return static_cast<unsigned char>(buffer_[next_]);
  }
  // Copies up to n bytes; returns how many there were.
  std::size_t read(std::byte* out, std::size_t n) {
    std::size_t done = 0;
    while (done < n && (next_ < end_ || refill())) {
      const std::size_t take = std::min(n - done, end_ - next_);
      std::memcpy(out + done, buffer_.data() + next_, take);
      next_ += take;
      done += take;
    }
    return done;
  }
  // The file offset of the next byte get() returns.
  std::uint64_t offset() const { return at_ - (end_ - next_); }
  // Skips to the next `c`, leaving it unread; false at the end of the file.
  bool skip_to(char c) {
    for (;;) {
      if (next_ == end_ && !refill()) return false;
      const void* hit = std::memchr(buffer_.data() + next_, c, end_ - next_);
      if (hit) {
        next_ = static_cast<std::size_t>(static_cast<const char*>(hit) - buffer_.data());
        return true;
      }
      next_ = end_;
    }
  }

 private:
  bool refill() {
    in_.read(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    end_ = static_cast<std::size_t>(in_.gcount());
    next_ = 0;
    at_ += end_;
    return end_ > 0;
  }

  std::ifstream in_;
  std::vector<char> buffer_ = std::vector<char>(1 << 18);
  std::size_t next_ = 0, end_ = 0;
  std::uint64_t at_;  // the file offset just past the buffer
};

class HeadReader {
 public:
  explicit HeadReader(const fs::path& file) : file_(file), in_(file, 0) {}

  // The elements up to the appended data (every inline array's content skipped over).
  Head read() {
    std::string tag, section;
    std::optional<std::uint64_t> appended_start;
    bool appended_base64 = false;
    while (in_.skip_to('<')) {
      in_.get();
      tag.clear();
      for (int c; (c = in_.get()) != '>';) {
        if (c < 0) fail("ends inside an XML tag");
        tag.push_back(static_cast<char>(c));
        if (tag.size() > (1u << 20)) fail("has an XML tag longer than 1 MB");
      }
      if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
      if (tag[0] == '/') {
        if (tag.substr(1, tag.find_first_of(" \t\r\n", 1) - 1) == section) section.clear();
        continue;
      }
      const std::string name = tag.substr(0, tag.find_first_of(" \t\r\n/"));
      const bool closes_itself = tag.back() == '/';
      if (name == "VTKFile") {
        head_.type = xml_attribute(tag, "type").value_or("");
        head_.byte_order = xml_attribute(tag, "byte_order").value_or("LittleEndian");
        head_.compressor = xml_attribute(tag, "compressor").value_or("");
        const auto header = xml_attribute(tag, "header_type").value_or("UInt32");
        if (header != "UInt32" && header != "UInt64") fail("unknown header_type \"" + header + "\"");
        head_.wide_headers = header == "UInt64";
      } else if (name == "Piece") {
        ++head_.pieces;
        head_.points = count(tag, "NumberOfPoints");
        head_.cells = count(tag, "NumberOfCells");
      } else if (name == "Points" || name == "Cells" || name == "PointData" || name == "CellData" ||
                 name == "FieldData") {
        section = closes_itself ? "" : name;
      } else if (name == "DataArray" || name == "Array") {
        head_.arrays.push_back(array(tag, section, closes_itself));
      } else if (name == "AppendedData") {
        appended_base64 = xml_attribute(tag, "encoding").value_or("raw") == "base64";
        if (!in_.skip_to('_')) fail("has appended data without its '_' start");
        in_.get();
        appended_start = in_.offset();
        break;
      }
    }
    for (auto& a : head_.arrays) {
      if (a.encoding != Encoding::Raw) continue;
      if (!appended_start) fail("array '" + a.name + "' is appended, but the file has no appended data");
      a.position += *appended_start;
      if (appended_base64) a.encoding = Encoding::Base64;
    }
    return head_;
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const { throw Error(file_.string() + ": " + problem); }

  std::uint64_t count(const std::string& tag, const char* what) const {
    const auto text = xml_attribute(tag, what);
    if (!text) fail(std::string("a Piece without ") + what);
    const auto value = xml_count(*text);
    if (!value) fail(std::string(what) + " \"" + *text + "\" is not a count");
    return *value;
  }

  ArrayHead array(const std::string& tag, const std::string& section, bool closes_itself) {
    ArrayHead a;
    a.section = section;
    a.name = xml_attribute(tag, "Name").value_or(section);
    a.type_name = xml_attribute(tag, "type").value_or("");
    a.type = xml_type(a.type_name);
    const auto components = xml_attribute(tag, "NumberOfComponents").value_or("1");
    a.components = std::atoi(components.c_str());
    if (a.components < 1 || a.components > 1024 || std::to_string(a.components) != components)
      fail("array '" + a.name + "' has NumberOfComponents \"" + components + "\"");
    const auto format = xml_attribute(tag, "format").value_or("ascii");
    if (format == "appended") {
      a.encoding = Encoding::Raw;  // base64 instead if the appended data says so
      const auto offset = xml_attribute(tag, "offset");
      if (!offset) fail("appended array '" + a.name + "' has no offset");
      const auto position = xml_count(*offset);
      if (!position) fail("array '" + a.name + "' has offset \"" + *offset + "\"");
      a.position = *position;
    } else if (format == "binary" || format == "ascii") {
      a.encoding = format == "binary" ? Encoding::Base64 : Encoding::Ascii;
      a.position = in_.offset();
      a.empty = closes_itself;
    } else {
      fail("array '" + a.name + "' has format \"" + format + "\"");
    }
    return a;
  }

  fs::path file_;
  Cursor in_;
  Head head_;
};

// Each character's base64 value (0-63), or what else it is.
constexpr std::uint8_t kSpace = 64, kPad = 65, kInvalid = 66;
constexpr std::array<std::uint8_t, 256> kBase64 = [] {
  std::array<std::uint8_t, 256> table{};
  table.fill(kInvalid);
  for (int c = 0; c < 26; ++c) {
    table['A' + c] = static_cast<std::uint8_t>(c);
    table['a' + c] = static_cast<std::uint8_t>(26 + c);
  }
  for (int c = 0; c < 10; ++c) table['0' + c] = static_cast<std::uint8_t>(52 + c);
  table['+'] = 62;
  table['/'] = 63;
  for (char c : {' ', '\t', '\n', '\r', '\v', '\f'}) table[static_cast<unsigned char>(c)] = kSpace;
  table['='] = kPad;
  return table;
}();

// The values of one array, front to back, in the array's own type (little-endian): raw or
// base64 bytes, in zlib blocks or not, or ASCII numbers converted.
class ArrayReader {
 public:
  ArrayReader(const fs::path& file, const Head& head, const ArrayHead& array)
      : file_(file), array_(array), width_(array.type ? array.type->width : 1), in_(file, array.position),
        file_bytes_(fs::file_size(file)), wide_(head.wide_headers), zlib_(!head.compressor.empty()) {
    if (array.encoding != Encoding::Ascii) start_binary();
  }

  // The next n values, each as wide as the array's type; throws if the array ends first.
  void read(std::byte* out, std::size_t n) {
    if (array_.encoding == Encoding::Ascii) {
      for (std::size_t k = 0; k < n; ++k) parse(out + k * width_);
      return;
    }
    std::size_t bytes = n * width_;
    while (bytes > 0) {
      if (next_ == block_.size() && !next_block()) ends();
      const std::size_t take = std::min(bytes, block_.size() - next_);
      std::memcpy(out, block_.data() + next_, take);
      next_ += take;
      out += take;
      bytes -= take;
    }
  }

  std::int64_t integer() {
    std::byte v[8];
    read(v, 1);
    switch (array_.type->vtk_type) {
      case VTK_TYPE_INT8: return as<std::int8_t>(v);
      case VTK_TYPE_UINT8: return as<std::uint8_t>(v);
      case VTK_TYPE_INT16: return as<std::int16_t>(v);
      case VTK_TYPE_UINT16: return as<std::uint16_t>(v);
      case VTK_TYPE_INT32: return as<std::int32_t>(v);
      case VTK_TYPE_UINT32: return as<std::uint32_t>(v);
      case VTK_TYPE_INT64: return as<std::int64_t>(v);
      default: {
        const auto u = as<std::uint64_t>(v);
        if (u > static_cast<std::uint64_t>(INT64_MAX)) fail("has a value beyond 64-bit integers");
        return static_cast<std::int64_t>(u);
      }
    }
  }

  double real() {
    if (array_.type->integral) return static_cast<double>(integer());
    std::byte v[8];
    read(v, 1);
    return array_.type->vtk_type == VTK_TYPE_FLOAT32 ? as<float>(v) : as<double>(v);
  }

  // All the bytes of a String array (ASCII: one character code per value), its strings split
  // at their terminating zeros.
  std::vector<std::string> strings() {
    std::string bytes;
    if (array_.encoding == Encoding::Ascii) {
      for (std::byte v[8]; parse_string_char(v);) bytes.push_back(static_cast<char>(v[0]));
    } else {
      while (next_ < block_.size() || next_block()) {
        bytes.append(reinterpret_cast<const char*>(block_.data()) + next_, block_.size() - next_);
        next_ = block_.size();
        if (bytes.size() > (std::size_t{64} << 20)) fail("holds more than 64 MB of text");
      }
    }
    std::vector<std::string> out;
    for (std::size_t start = 0, end; start < bytes.size(); start = end + 1) {
      end = bytes.find('\0', start);
      if (end == std::string::npos) end = bytes.size();
      out.push_back(bytes.substr(start, end - start));
    }
    return out;
  }

 private:
  template <class T>
  static T as(const std::byte* v) {
    T value;
    std::memcpy(&value, v, sizeof(T));
    return value;
  }

  [[noreturn]] void fail(const std::string& problem) const {
    throw Error(file_.string() + ": array '" + array_.name + "' " + problem);
  }
  [[noreturn]] void ends() const { fail("ends before its values do (truncated or corrupt file)"); }

  // Decoded bytes from the file: raw, or base64 with whitespace between groups.
  void decode(std::byte* out, std::size_t n) {
    if (array_.encoding == Encoding::Raw) {
      if (in_.read(out, n) != n) ends();
      return;
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (decoded_next_ == decoded_count_) decode_group();
      out[k] = decoded_[decoded_next_++];
    }
  }

  void decode_group() {
    std::uint32_t values[4];
    int padding = 0;
    for (int k = 0; k < 4;) {
      const int c = in_.get();
      if (c < 0 || c == '<') ends();
      const std::uint8_t v = kBase64[static_cast<std::size_t>(c)];
      if (v == kSpace) continue;
      if (v == kPad && k >= 2) {
        ++padding;
        values[k++] = 0;
        continue;
      }
      if (padding > 0 || v > 63) fail("is not valid base64");
      values[k++] = v;
    }
    const std::uint32_t bits = (values[0] << 18) | (values[1] << 12) | (values[2] << 6) | values[3];
    decoded_[0] = static_cast<std::byte>(bits >> 16);
    decoded_[1] = static_cast<std::byte>(bits >> 8);
    decoded_[2] = static_cast<std::byte>(bits);
    decoded_count_ = static_cast<std::size_t>(3 - padding);
    decoded_next_ = 0;
  }

  std::uint64_t header_word() {
    std::byte w[8]{};
    decode(w, wide_ ? 8 : 4);
    return wide_ ? as<std::uint64_t>(w) : as<std::uint32_t>(w);
  }

  // The block header: one byte count, or zlib's block count, sizes and compressed sizes.
  void start_binary() {
    if (array_.empty) ends();
    if (!zlib_) {
      uncompressed_left_ = header_word();
      return;
    }
    const std::uint64_t blocks = header_word();
    block_size_ = header_word();
    last_size_ = header_word();
    if (blocks > file_bytes_ / (wide_ ? 8 : 4) || block_size_ > (std::uint64_t{1} << 28) || last_size_ > block_size_)
      fail("has a compression header that cannot be right (" + std::to_string(blocks) + " blocks of " +
           std::to_string(block_size_) + " bytes)");
    // A zlib stream has at least 8 bytes and all of them are in the file: the sizes read
    // cannot outgrow the file, whatever a damaged header claims.
    std::uint64_t total = 0;
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const std::uint64_t size = header_word();
      if (size < 8 || size > compressBound(static_cast<uLong>(block_size_)) + 64 || (total += size) > file_bytes_)
        fail("has a compressed block size (" + std::to_string(size) + " bytes) that zlib does not make");
      compressed_sizes_.push_back(size);
    }
  }

  bool next_block() {
    next_ = 0;
    if (!zlib_) {
      const std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(uncompressed_left_, 1 << 18));
      block_.resize(take);
      decode(block_.data(), take);
      uncompressed_left_ -= take;
      return take > 0;
    }
    if (block_index_ == compressed_sizes_.size()) {
      block_.clear();
      return false;
    }
    const bool last = block_index_ + 1 == compressed_sizes_.size();
    std::vector<std::byte> packed(compressed_sizes_[block_index_++]);
    decode(packed.data(), packed.size());
    uLongf size = static_cast<uLongf>(last && last_size_ > 0 ? last_size_ : block_size_);
    block_.resize(size);
    if (uncompress(reinterpret_cast<Bytef*>(block_.data()), &size, reinterpret_cast<const Bytef*>(packed.data()),
                   static_cast<uLong>(packed.size())) != Z_OK ||
        size != block_.size())
      fail("has a zlib block that does not inflate to its size (corrupt file)");
    return true;
  }

  // The next ASCII token, or "" at the end of the element's text.
  std::string token() {
    std::string text;
    for (int c; (c = in_.peek()) >= 0 && c != '<';) {
      in_.get();
      if (std::isspace(c)) {
        if (!text.empty()) break;
        continue;
      }
      text.push_back(static_cast<char>(c));
      if (text.size() > 64) fail("has a value longer than 64 characters");
    }
    return text;
  }

  // One ASCII value stored in the array's type.
  void parse(std::byte* out) {
    const std::string text = token();
    if (text.empty()) ends();
    char* end = nullptr;
    errno = 0;
    if (!array_.type->integral) {
      const double v = std::strtod(text.c_str(), &end);
      if (*end != '\0') fail("has \"" + text + "\", not a number");
      if (array_.type->vtk_type == VTK_TYPE_FLOAT32) {
        const float f = static_cast<float>(v);
        std::memcpy(out, &f, 4);
      } else {
        std::memcpy(out, &v, 8);
      }
      return;
    }
    const bool unsigned_type = array_.type->name[0] == 'U';
    if (unsigned_type && text[0] == '-') fail("has \"" + text + "\" in an unsigned array");
    const auto v = unsigned_type ? static_cast<std::int64_t>(std::strtoull(text.c_str(), &end, 10))
                                 : static_cast<std::int64_t>(std::strtoll(text.c_str(), &end, 10));
    if (*end != '\0' || errno == ERANGE) fail("has \"" + text + "\", not an integer");
    const int shift = static_cast<int>(8 * width_);
    const bool fits = width_ == 8 || (unsigned_type ? v >= 0 && v < (std::int64_t{1} << shift)
                                                    : v >= -(std::int64_t{1} << (shift - 1)) &&
                                                          v < (std::int64_t{1} << (shift - 1)));
    if (!fits) fail("has \"" + text + "\", beyond its type " + array_.type_name);
    std::memcpy(out, &v, width_);  // the low bytes, little-endian
  }

  bool parse_string_char(std::byte* out) {
    const std::string text = token();
    if (text.empty()) return false;
    char* end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (*end != '\0' || v < -128 || v > 255) fail("has \"" + text + "\", not a character code");
    out[0] = static_cast<std::byte>(v);
    return true;
  }

  fs::path file_;
  ArrayHead array_;
  std::size_t width_;
  Cursor in_;
  std::uint64_t file_bytes_;
  bool wide_, zlib_;
  std::byte decoded_[3]{};
  std::size_t decoded_next_ = 0, decoded_count_ = 0;
  std::uint64_t uncompressed_left_ = 0, block_size_ = 0, last_size_ = 0;
  std::vector<std::uint64_t> compressed_sizes_;
  std::size_t block_index_ = 0;
  std::vector<std::byte> block_;
  std::size_t next_ = 0;
};

// A point or cell array carried with the records.
struct Carried {
  ArrayReader reader;
  std::size_t offset;  // of its tuple in the record
  int components;
};

class VtuReader {
 public:
  VtuReader(const fs::path& file, MeshSink& sink) : file_(file), sink_(sink), head_(HeadReader(file).read()) {}

  void read() {
    check_head();
    const auto patch = patch_array();
    FieldSet node_layout = layout("PointData", {kPointIds});
    FieldSet cell_layout = layout("CellData", {kCellIds, kGhostType, patch});
    sink_.layout(node_layout, cell_layout);
    read_field_data();
    read_nodes(node_layout);
    sink_.expect_tets(count_tets());
    read_cells(cell_layout, patch);
  }

 private:
  static constexpr const char* kGhostType = "vtkGhostType";

  [[noreturn]] void fail(const std::string& problem) const { throw Error(file_.string() + ": " + problem); }

  ArrayReader open(const ArrayHead& a) const { return ArrayReader(file_, head_, a); }

  const ArrayHead& required(const std::string& section, const std::string& name, bool integral) const {
    const ArrayHead* a = head_.find(section, name);
    if (!a) fail("has no " + (name.empty() ? section : name) + " array");
    if (!a->type || (integral && !a->type->integral))
      fail("array '" + a->name + "' has type " + a->type_name + ", not " + (integral ? "an integer" : "a number"));
    return *a;
  }

  void check_head() const {
    if (head_.type != "UnstructuredGrid") fail("not a VTK UnstructuredGrid file");
    if (head_.pieces != 1) fail("has " + std::to_string(head_.pieces) + " pieces, a serial .vtu has one");
    if (required("Points", "", false).components != 3) fail("points do not have 3 components");
    for (const char* name : {"connectivity", "offsets", "types"}) required("Cells", name, true);
  }

  std::string patch_array() const {
    for (const char* alias : kPatchAliases)
      if (head_.find("CellData", alias)) return alias;
    return "";
  }

  // The arrays of a section other than those the format gives a meaning, in file order.
  FieldSet layout(const std::string& section, const std::vector<std::string>& meant) const {
    FieldSet set;
    for (const auto& a : head_.arrays) {
      if (a.section != section) continue;
      const bool is_meant = std::find(meant.begin(), meant.end(), a.name) != meant.end();
      if (!a.type) {
        if (is_meant) required(section, a.name, true);
        fail((section == "PointData" ? "point" : "cell") + std::string(" array '") + a.name + "' is not numeric");
      }
      if (is_meant) {
        required(section, a.name, true);
        continue;
      }
      set.fields.push_back(Field{a.name, a.type->vtk_type, a.components, {}});
    }
    return set;
  }

  std::vector<Carried> carried(const std::string& section, const FieldSet& layout) const {
    std::vector<Carried> out;
    std::size_t offset = 0;
    for (const auto& f : layout.fields) {
      out.push_back(Carried{open(*head_.find(section, f.name)), offset, f.components});
      offset += f.tuple_bytes();
    }
    return out;
  }

  static void fill_record(std::vector<Carried>& arrays, std::vector<std::byte>& record) {
    for (auto& a : arrays) a.reader.read(record.data() + a.offset, static_cast<std::size_t>(a.components));
  }

  void read_field_data() {
    std::vector<std::string> history, names, tets;
    for (const auto& a : head_.arrays) {
      if (a.section != "FieldData" || a.type_name != "String") continue;
      if (a.name == kHistory) history = open(a).strings();
      if (a.name == kPatchNames) names = open(a).strings();
      if (a.name == kReferenceTets) tets = open(a).strings();
    }
    for (const auto& line : names) {
      const auto equals = line.find('=');
      char* end = nullptr;
      const long id = equals == std::string::npos ? 0 : std::strtol(line.substr(0, equals).c_str(), &end, 10);
      if (equals == std::string::npos || equals == 0 || *end != '\0' || id < INT32_MIN || id > INT32_MAX)
        fail(std::string("field data ") + kPatchNames + " has \"" + line + "\", not id=name");
      sink_.patch_name(static_cast<std::int32_t>(id), line.substr(equals + 1));
    }
    sink_.field_data(history, parse_reference_tets(tets, file_.string()));
  }

  void read_nodes(const FieldSet& layout) {
    std::vector<GlobalId> ids;  // by position; 8 bytes a node, the one array held whole
    if (const ArrayHead* a = head_.find("PointData", kPointIds)) {
      ArrayReader reader = open(*a);
      for (std::uint64_t p = 0; p < head_.points; ++p) {
        ids.push_back(reader.integer());
        if (ids.back() < 0) fail(std::string(kPointIds) + " has a negative id " + std::to_string(ids.back()));
      }
    }
    ArrayReader points = open(required("Points", "", false));
    auto arrays = carried("PointData", layout);
    std::vector<std::byte> record(layout.record_bytes());
    for (std::uint64_t p = 0; p < head_.points; ++p) {
      const double xyz[3] = {points.real(), points.real(), points.real()};
      fill_record(arrays, record);
      sink_.node(ids.empty() ? static_cast<GlobalId>(p) : ids[p], xyz, record);
    }
    point_ids_ = std::move(ids);
  }

  std::int64_t count_tets() const {
    ArrayReader types = open(required("Cells", "types", true));
    std::int64_t tets = 0;
    for (std::uint64_t c = 0; c < head_.cells; ++c) tets += types.integer() == VTK_TETRA ? 1 : 0;
    return tets;
  }

  void read_cells(const FieldSet& layout, const std::string& patch_name) {
    ArrayReader types = open(required("Cells", "types", true));
    ArrayReader offsets = open(required("Cells", "offsets", true));
    ArrayReader connectivity = open(required("Cells", "connectivity", true));
    auto optional = [&](const std::string& name) {
      const ArrayHead* a = name.empty() ? nullptr : head_.find("CellData", name);
      return a ? std::optional<ArrayReader>(open(*a)) : std::nullopt;
    };
    auto ids = optional(kCellIds), ghosts = optional(kGhostType), patches = optional(patch_name);
    auto arrays = carried("CellData", layout);
    std::vector<std::byte> record(layout.record_bytes());
    std::int64_t previous_end = 0;
    for (std::uint64_t c = 0; c < head_.cells; ++c) {
      const auto type = types.integer();
      const auto end = offsets.integer();
      const int want = type == VTK_TETRA ? 4 : type == VTK_TRIANGLE ? 3 : -1;
      if (want < 0)
        fail("unsupported cell type " + std::to_string(type) + " (cell " + std::to_string(c) +
             "); only tetrahedra (10) and triangles (5) are accepted");
      if (end - previous_end != want)
        fail("cell " + std::to_string(c) + " has " + std::to_string(end - previous_end) + " points");
      previous_end = end;
      GlobalId nodes[4];
      for (int k = 0; k < want; ++k) {
        const auto p = connectivity.integer();
        if (p < 0 || static_cast<std::uint64_t>(p) >= head_.points)
          fail("cell " + std::to_string(c) + " refers to point " + std::to_string(p) + ", out of range [0, " +
               std::to_string(head_.points) + ")");
        nodes[k] = point_ids_.empty() ? p : point_ids_[static_cast<std::size_t>(p)];
      }
      const GlobalId id = ids ? ids->integer() : static_cast<GlobalId>(c);
      if (id < 0) fail(std::string(kCellIds) + " has a negative id " + std::to_string(id));
      const bool ghost = ghosts && ghosts->integer() != 0;
      const auto patch = patches ? patches->integer() : 1;
      fill_record(arrays, record);
      if (ghost) continue;
      if (want == 4)
        sink_.tet(id, {nodes[0], nodes[1], nodes[2], nodes[3]}, record);
      else
        sink_.triangle(id, static_cast<std::int32_t>(patch), {nodes[0], nodes[1], nodes[2]}, record);
    }
  }

  fs::path file_;
  MeshSink& sink_;
  Head head_;
  std::vector<GlobalId> point_ids_;
};

}  // namespace

bool vtu_streamable(const fs::path& file) {
  const Head head = HeadReader(file).read();
  return head.byte_order == "LittleEndian" && (head.compressor.empty() || head.compressor == "vtkZLibDataCompressor") &&
         head.pieces <= 1;
}

void read_vtu(const fs::path& file, MeshSink& sink) { VtuReader(file, sink).read(); }

}  // namespace remesh
