#include "tool.hpp"

#include <malloc.h>
#include <vtkLogger.h>
#include <vtkOutputWindow.h>
#include <vtkSmartPointer.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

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

std::vector<std::filesystem::path> StageFiles::inputs(const SizeSpec* spec) const {
  std::vector<std::filesystem::path> read{input};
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

void MarkFlags::declare(CLI::App& app, MarkOptions& options) {
  app.add_option("--max-volume-change", volume_change, "mark tets whose volume changed by more than this fraction");
  app.add_flag("--no-quality", no_quality, "skip the quality criteria");
  app.add_flag("--no-invalid", no_invalid, "skip the non-positive volume criterion");
  app.add_flag("--no-size", no_size, "skip the size deviation criterion");
  app.add_option("--min-angle", options.min_angle, "boundary triangle minimum angle, degrees")->capture_default_str();
  app.add_option("--max-sliver", options.max_sliver, "sliver value lambda threshold")->capture_default_str();
  app.add_option("--max-skewness", options.max_skewness, "skewness kappa threshold")->capture_default_str();
  app.add_option("--sigma", options.sigma, "size relaxation factor")->capture_default_str();
  app.add_option("--grow", options.grow_loops,
                 "node layers around every invalid, overlapping or moved mark (default: what each needs)");
}

void MarkFlags::apply(MarkOptions& options) const {
  options.quality = !no_quality;
  options.invalid = !no_invalid;
  options.size = !no_size;
  if (volume_change != 0) options.max_volume_change = volume_change;
}

void FillFlags::declare(CLI::App& app, RemeshOptions& options) {
  app.add_option("--max-enlarge", options.max_enlarge, "node layers a failing region may grow by")->capture_default_str();
  app.add_option("--filler", filler, "hole filler: gmsh (graded sizes) or cgal (one size per hole; Gmsh where it fails)")
      ->capture_default_str()
      ->check(CLI::IsMember({"gmsh", "cgal"}));
  app.add_option("--algorithm", algorithm, "Gmsh 3D algorithm: hxt (fast) or delaunay (deterministic)")
      ->capture_default_str()
      ->check(CLI::IsMember({"hxt", "delaunay"}));
  app.add_option("--size-factor", options.fill.size_factor,
                 "fraction of the target size asked of Gmsh (it makes longer edges than asked)")
      ->capture_default_str();
  app.add_option("--fill-threads", options.fill.threads,
                 "Gmsh threads per rank for holes of 20,000+ boundary triangles; 0: the rank's share "
                 "of its node's cores by fill work (ranks waiting for others leave their cores free)")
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
                 "degrees between neighbouring wall triangles' normals above which their edge is a feature "
                 "curve the wall remeshing keeps")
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
  app.add_option("--tolerance", options.plan.tolerance, "imbalance (max/mean) accepted without repair")
      ->capture_default_str();
  app.add_option("--margin", options.margin,
                 "node layers kept around each region on its rank, for remesh-fill's enlargements "
                 "(as many as the enlargements a region may need)")
      ->capture_default_str();
}

void declare_balance_flags(CLI::App& app, BalanceOptions& options) {
  app.add_option("--threshold", options.threshold, "imbalance (max/mean) above which the mesh is repartitioned")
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
  // faults (the demo's first step, 2 ranks: 0.75 -> 0.62 s with blocks up to 64 MB from the
  // heap and up to 128 MB of free heap kept per process).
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

}  // namespace remesh
