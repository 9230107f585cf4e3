#include "tool.hpp"

#include <malloc.h>
#include <vtkLogger.h>
#include <vtkOutputWindow.h>
#include <vtkSmartPointer.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <unistd.h>

#include "vtu_common.hpp"

namespace fs = std::filesystem;

namespace remesh {

namespace {
class QuietOutputWindow : public vtkOutputWindow {
 public:
  static QuietOutputWindow* New() { return new QuietOutputWindow; }  // VTK's factory idiom
  void DisplayText(const char*) override {}
};

// A message as one printable line: a garbage file's bytes must not reach the terminal raw.
std::string printable(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c == '\n' || c == '\r' || c == '\t') {
      out += ' ';
    } else if (c < 0x20 || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

// The first option value that reads as a number but is not finite ("nan", "inf", "1e400"),
// as "--flag: 'value'", or "": CLI11's range checks let NaN through, and no tool has a use for
// an infinite or undefined value.
std::string non_finite_option(const CLI::App& app) {
  for (const CLI::Option* option : app.get_options()) {
    for (const auto& value : option->results()) {
      char* end = nullptr;
      const double x = std::strtod(value.c_str(), &end);  // past the double range: infinite
      const bool number = !value.empty() && end == value.c_str() + value.size();
      if (number && !std::isfinite(x))
        return option->get_name() + ": '" + value + "' is not a finite number";
    }
  }
  return "";
}
}  // namespace

ToolRun::ToolRun(const Comm& comm, const ToolInfo& info, std::string command_line)
    : comm_(comm), info_(info), command_line_(std::move(command_line)), clock_(comm, info.name) {}

void ToolRun::say(const std::string& line) const {
  if (comm_.rank() != 0) return;
  std::printf("%s: %s\n", info_.name.c_str(), line.c_str());
  std::fflush(stdout);
}

void ToolRun::record(Mesh& mesh) const {
  char when[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.3f", clock_.elapsed());
  mesh.history.push_back(info_.name + " " + REMESH_VERSION + " | " + command_line_ + " | ranks " +
                         std::to_string(comm_.size()) + " | " + when + " | " + seconds + " s");
}

void ToolRun::write_stats(const std::string& path, Json stats) {
  clock_.stop();
  stats["tool"] = info_.name;
  stats["ranks"] = comm_.size();
  stats["seconds"] = clock_.to_json();
  const auto peaks = comm_.allgather(peak_rss_bytes());
  std::vector<double> megabytes;
  for (auto b : peaks) megabytes.push_back(static_cast<double>(b) / (1 << 20));
  stats["peak_rss_mb_per_rank"] = megabytes;
  comm_.agree([&] {
    if (comm_.rank() == 0 && !path.empty()) write_file_atomically(path, stats.dump() + "\n");
  });
}

void StageFiles::declare(CLI::App& app, const std::string& input_help, const std::string& output_help) {
  app.add_option("-i,--input", input, input_help)->required();
  app.add_option("-o,--output", output, output_help)->required();
  app.add_option("--stats", stats, "write figures as JSON");
  app.add_flag("--compress", compress, "zlib-compress the pieces");
}

std::vector<fs::path> StageFiles::inputs(const SizeSpec* spec) const {
  std::vector<fs::path> read{input};
  if (spec)
    for (const auto& f : spec->files()) read.push_back(f);
  return read;
}

Mesh StageFiles::read(ToolRun& run, PieceCount count, Validation validation, const SizeSpec* spec,
                      Halos* halos) const {
  check_outputs(inputs(spec), output, stats, run.comm());
  run.phase("read");
  return read_pvtu(input, run.comm(), count, validation, halos);
}

void StageFiles::write(ToolRun& run, Mesh& mesh) const {
  run.phase("write");
  run.record(mesh);
  write_pvtu(mesh, output, run.comm(), {compress});
}

void StageFiles::finish(ToolRun& run, Mesh& mesh, const StageReport& report) const {
  write(run, mesh);
  run.write_stats(stats, report.stats);
  for (const auto& note : report.notes) run.say(note);
  run.say(report.summary);
}

std::string in_range(const std::string& help, const OptionRange& range) { return help + " " + range_text(range); }

void MarkFlags::declare(CLI::App& app, MarkOptions& options) {
  app.add_option("--max-volume-change", volume_change,
                 in_range("mark tets whose volume changed by more than this fraction", ranges::max_volume_change));
  app.add_flag("--no-quality", no_quality, "skip the quality criteria");
  app.add_flag("--no-invalid", no_invalid, "skip the non-positive volume criterion");
  app.add_flag("--no-size", no_size, "skip the size deviation criterion");
  app.add_option("--min-angle", options.min_angle,
                 in_range("boundary triangle minimum angle, degrees", ranges::min_angle))
      ->capture_default_str();
  app.add_option("--max-sliver", options.max_sliver, in_range("sliver value lambda threshold", ranges::max_sliver))
      ->capture_default_str();
  app.add_option("--max-skewness", options.max_skewness, in_range("skewness kappa threshold", ranges::max_skewness))
      ->capture_default_str();
  app.add_option("--sigma", options.sigma, in_range("size relaxation factor", ranges::sigma))->capture_default_str();
  app.add_option("--grow", options.grow_loops,
                 in_range("node layers around every invalid, overlapping or moved mark (default: what each needs)",
                          ranges::grow));
}

void MarkFlags::apply(MarkOptions& options) const {
  options.quality = !no_quality;
  options.invalid = !no_invalid;
  options.size = !no_size;
  if (volume_change != 0) options.max_volume_change = volume_change;
}

void FillFlags::declare(CLI::App& app, RemeshOptions& options) {
  app.add_option("--max-enlarge", options.max_enlarge,
                 in_range("node layers a failing region may grow by", ranges::max_enlarge))
      ->capture_default_str();
  app.add_option("--filler", filler, "hole filler: gmsh (graded sizes) or cgal (one size per hole; Gmsh where it fails)")
      ->capture_default_str()
      ->check(CLI::IsMember({"gmsh", "cgal"}));
  app.add_option("--algorithm", algorithm, "Gmsh 3D algorithm: hxt (fast) or delaunay (deterministic)")
      ->capture_default_str()
      ->check(CLI::IsMember({"hxt", "delaunay"}));
  app.add_option("--size-factor", options.fill.size_factor,
                 in_range("fraction of the target size the first fill asks of Gmsh (it makes longer edges than "
                          "asked; each fill is then corrected by its tet count)",
                          ranges::size_factor))
      ->capture_default_str();
  app.add_option("--fill-threads", options.fill.threads,
                 in_range("Gmsh threads per rank for holes of 20,000+ boundary triangles; 0: the rank's share "
                          "of its node's cores by fill work (ranks waiting for others leave their cores free)",
                          ranges::fill_threads))
      ->capture_default_str();
  app.add_flag("--remesh-walls", options.walls.remesh,
               "remesh the wall triangles of regions whose walls remesh-mark marked (paper section 4), "
               "feature curves first; without it every wall triangle is kept");
  auto* cad = app.add_option("--geometry", geometry,
                              "CAD the walls came from (.step/.stp, .iges/.igs, .brep, .geo): new wall nodes go on "
                              "its faces and curves, for the patches whose walls lie on it (default: on the old walls)")
                  ->needs("--remesh-walls");
  app.add_flag("--match-patches", options.cad.match_patches,
               "match patches to CAD faces by where their walls lie even if the file has physical surfaces "
               "(without physical surfaces that is what is done)")
      ->needs(cad);
  app.add_option("--cad-scale", options.cad.scale,
                 "mesh units per CAD unit (OpenCASCADE reads STEP and IGES in mm: 0.001 for a mesh in metres); "
                 "default: found by the match")
      ->needs(cad)
      ->check(CLI::PositiveNumber);
  app.add_option("--feature-angle", options.walls.feature_angle,
                 in_range("degrees between neighbouring wall triangles' normals above which their edge is a "
                          "feature curve the wall remeshing keeps",
                          ranges::feature_angle))
      ->capture_default_str();
}

void FillFlags::apply(RemeshOptions& options) const {
  options.fill.filler = filler == "cgal" ? Filler::Cgal : Filler::Gmsh;
  options.fill.algorithm = algorithm == "hxt" ? FillAlgorithm::Hxt : FillAlgorithm::Delaunay;
  options.walls.sigma = options.fill.sigma;
}

std::unique_ptr<Geometry> load_geometry(const std::string& path, const Comm& comm) {
  if (path.empty()) return nullptr;
  return comm.agree([&] { return std::make_unique<Geometry>(path); });
}

void declare_repartition_flags(CLI::App& app, RepartitionStageOptions& options) {
  app.add_option("--tolerance", options.plan.tolerance,
                 in_range("imbalance (max/mean) accepted without repair", ranges::tolerance))
      ->capture_default_str();
  app.add_option("--margin", options.margin,
                 in_range("node layers kept around each region on its rank, for remesh-fill's enlargements "
                          "(as many as the enlargements a region may need)",
                          ranges::margin))
      ->capture_default_str();
  app.add_option("--split-above", options.split.split_above,
                 in_range("a region whose work (its tets with the margin) is more than this many times the mean "
                          "work per rank is cut into parts that several ranks fill (0: never)",
                          ranges::split_above))
      ->capture_default_str();
  app.add_option("--split-min-parts", options.split.min_parts,
                 in_range("nor into fewer parts than this (the cut costs a third to a half of the region's fill "
                          "on one rank)",
                          ranges::split_min_parts))
      ->capture_default_str();
  app.add_option("--split-min-tets", options.split.min_tets,
                 in_range("nor a region of fewer tets than this with its margin (below, the cut and the passes over "
                          "it cost more than the fill they spread)",
                          ranges::split_min_tets))
      ->capture_default_str();
}

void declare_balance_flags(CLI::App& app, BalanceOptions& options) {
  app.add_option("--threshold", options.threshold,
                 in_range("imbalance (max/mean) above which the mesh is repartitioned", ranges::threshold))
      ->capture_default_str();
}

std::optional<SizeSpec> load_size_spec(const std::string& path, const Comm& comm) {
  if (path.empty()) return std::optional<SizeSpec>();
  return comm.agree([&] { return std::optional<SizeSpec>(SizeSpec::load(path)); });
}

int run_tool(int argc, char** argv, const ToolInfo& info, const std::function<void(CLI::App&)>& options,
             const std::function<void(ToolRun&)>& body) {
  // glibc hands large freed blocks back to the kernel at once and faults them in again on the
  // next use: the intersection walk's per-round buffers spent a sixth of its time in page
  // faults. So blocks up to 64 MB come from the heap, and up to 128 MB of it is kept free.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
  MpiSession session(argc, argv);
  Comm comm(MPI_COMM_WORLD);
  // VTK would print its own multi-line reports; the readers' errors are caught and rethrown
  // as one line (io.cpp), so its output window stays quiet.
  auto quiet = vtkSmartPointer<QuietOutputWindow>::New();
  vtkOutputWindow::SetInstance(quiet);
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);

  std::string command_line;
  for (int k = 1; k < argc; ++k) command_line += (k > 1 ? " " : "") + std::string(argv[k]);

  CLI::App app{info.summary, info.name};
  app.set_version_flag("--version", info.name + " " + REMESH_VERSION);
  options(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Every rank parses the same arguments, so every rank takes the same branch here.
    int status = 0;
    if (comm.rank() == 0)
      status = app.exit(e);
    else
      status = e.get_exit_code() == 0 ? 0 : 2;
    return status == 0 ? 0 : 2;
  }
  if (const auto bad = non_finite_option(app); !bad.empty()) {
    if (comm.rank() == 0) std::fprintf(stderr, "%s: error: %s\n", info.name.c_str(), printable(bad).c_str());
    return 2;
  }

  try {
    ToolRun run(comm, info, command_line);
    body(run);
    run.clock().stop();
    return 0;
  } catch (const OptionError& e) {
    if (comm.rank() == 0) std::fprintf(stderr, "%s: error: %s\n", info.name.c_str(), printable(e.what()).c_str());
    return 2;
  } catch (const CollectiveError& e) {
    // Every rank holds the same message: one prints it, all end normally.
    if (comm.rank() == 0) std::fprintf(stderr, "%s: error: %s\n", info.name.c_str(), printable(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {
    // Only this rank knows: the others may be waiting in a collective, so end them all.
    std::fprintf(stderr, "%s: error (rank %d): %s\n", info.name.c_str(), comm.rank(), printable(e.what()).c_str());
    std::fflush(stderr);
    MPI_Abort(comm.raw(), 1);
    return 1;
  }
}

void check_outputs(const std::vector<fs::path>& inputs, const fs::path& mesh_output, const fs::path& stats,
                   const Comm& comm, MeshOutput kind) {
  std::string error;
  if (comm.rank() == 0) {
    // What is read: every input, and the pieces of an input .pvtu.
    std::vector<fs::path> read;
    for (const auto& in : inputs) {
      read.push_back(in);
      if (in.extension() == ".pvtu" && fs::is_regular_file(in)) {
        try {
          for (const auto& piece : pvtu_pieces(in)) read.push_back(piece);
        } catch (const Error&) {
          // An unreadable input is reported by the reader, with more detail.
        }
      }
    }
    // What is written: the .pvtu, a piece per rank, the stats file.
    std::vector<std::pair<fs::path, std::string>> written;  // path, what names it
    if (!mesh_output.empty()) {
      const std::string extension = kind == MeshOutput::Cgns ? ".cgns" : ".pvtu";
      if (mesh_output.extension() != extension)
        error = mesh_output.string() + ": output name must end in " + extension;
      written.emplace_back(mesh_output, mesh_output.string() + ": output");
    }
    if (!mesh_output.empty() && kind == MeshOutput::Pvtu) {
      const fs::path folder = mesh_output.parent_path().empty() ? fs::path(".") : mesh_output.parent_path();
      for (int p = 0; p < comm.size(); ++p)
        written.emplace_back(folder / piece_name(mesh_output, p),
                             mesh_output.string() + ": its piece " + piece_name(mesh_output, p));
    }
    if (!stats.empty()) written.emplace_back(stats, stats.string() + ": the --stats file");
    auto same = [](const fs::path& a, const fs::path& b) {
      std::error_code ec;
      if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
      return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
    };
    for (std::size_t k = 0; k < written.size() && error.empty(); ++k) {
      const auto& [path, what] = written[k];
      for (const auto& in : read)
        if (same(path, in)) {
          error = what + " would overwrite the input " + in.string();
          break;
        }
      for (std::size_t j = 0; j < k && error.empty(); ++j)
        if (same(path, written[j].first)) error = what + " is also " + written[j].second;
      if (!error.empty()) break;
      const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
      std::error_code ec;
      if (fs::is_directory(path, ec))
        error = what + " is a directory";
      else if (!fs::is_directory(folder, ec))
        error = what + ": the folder " + folder.string() + " does not exist";
      else if (::access(folder.c_str(), W_OK) != 0)
        error = what + ": the folder " + folder.string() + " is not writable";
    }
  }
  comm.raise_if_any(error);
}

std::string patch_list(const Mesh& mesh) {
  if (mesh.patch_names.empty()) return "";
  std::string out = ", patches";
  for (const auto& name : mesh.patch_names) out += " " + name;
  return out;
}

}  // namespace remesh
