#pragma once
// The boundary every tool's main goes through: MPI session, command line (CLI11), the
// one-line error, exit status (0 ok, 1 invalid input or failure, 2 usage) and all ranks ending.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "comm.hpp"
#include "geometry.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "json.hpp"
#include "mesh.hpp"
#include "sizing.hpp"
#include "stages.hpp"
#include "stopwatch.hpp"

namespace remesh {

struct ToolInfo {
  std::string name;     // remesh-split, ...
  std::string summary;  // one line for --help
};

class ToolRun {
 public:
  ToolRun(const Comm& comm, const ToolInfo& info, std::string command_line);
  const Comm& comm() const { return comm_; }
  Stopwatch& clock() { return clock_; }
  void phase(const std::string& name) { clock_.phase(name); }
  // Prints on rank 0 only, prefixed by the tool's name.
  void say(const std::string& line) const;
  // Appends this run to the mesh's RemeshHistory: tool, version, arguments, ranks, wall time.
  void record(Mesh& mesh) const;
  // Writes `stats` (plus timings) as JSON on rank 0 if path is non-empty. Collective.
  void write_stats(const std::string& path, Json stats);

 private:
  const Comm& comm_;
  ToolInfo info_;
  std::string command_line_;
  Stopwatch clock_;
};

// The files of a stage that turns one distributed mesh into another: -i, -o, --stats and
// --compress, the check before any work that nothing written is an input (the mesh, its
// pieces, the size spec and its background mesh) and can be written, and the read and write
// phases.
struct StageFiles {
  std::string input, output, stats;
  bool compress = false;

  void declare(CLI::App& app, const std::string& input_help, const std::string& output_help);
  // One piece per rank unless told otherwise; `spec`: the size specification the run uses, if
  // any (load it first); `halos`: the reader's halos handed back (read_pvtu). Collective.
  Mesh read(ToolRun& run, PieceCount count = PieceCount::OnePerRank, Validation validation = Validation::Full,
            const SizeSpec* spec = nullptr, Halos* halos = nullptr) const;
  // What the run reads: the input and the size spec's files. Nothing written may be one.
  std::vector<std::filesystem::path> inputs(const SizeSpec* spec) const;
  // Records the run in RemeshHistory and writes atomically. Collective.
  void write(ToolRun& run, Mesh& mesh) const;
  // write(), then the stage's figures to --stats and its lines on rank 0. Collective.
  void finish(ToolRun& run, Mesh& mesh, const StageReport& report) const;
};

// An option's help with the range the library checks it against (stages.hpp).
std::string in_range(const std::string& help, const OptionRange& range);

// The flags of a stage, declared alike by its own tool and by remesh-cycle: bound to the
// stage's options; apply() after parsing sets what a flag does not hold itself.
struct MarkFlags {
  bool no_quality = false, no_invalid = false, no_size = false;
  double volume_change = 0;
  void declare(CLI::App& app, MarkOptions& options);
  void apply(MarkOptions& options) const;
};
struct FillFlags {  // --filler, --algorithm, --size-factor, --remesh-walls, --geometry, --cad-scale, ...
  std::string filler = "gmsh", algorithm = "hxt", geometry;
  void declare(CLI::App& app, RemeshOptions& options);
  void apply(RemeshOptions& options) const;
};
// The CAD of --geometry on every rank, or none for an empty path. Collective: a file Gmsh
// cannot read ends every rank with the same error.
std::unique_ptr<Geometry> load_geometry(const std::string& path, const Comm& comm);
void declare_repartition_flags(CLI::App& app, RepartitionStageOptions& options);  // --tolerance, --margin
void declare_balance_flags(CLI::App& app, BalanceOptions& options);                // --threshold

// Runs collective work on what was read from `file` (a check, a stage) and returns what it
// returns: a CollectiveError it raises comes back naming the file, as every tool error does.
template <class Work>
auto check_input(const std::string& file, Work&& work) {
  try {
    return work();
  } catch (const OptionError&) {
    throw;
  } catch (const CollectiveError& e) {
    throw CollectiveError(file + ": " + e.what());
  }
}

// The size specification at `path` on every rank, or none for an empty path. Collective:
// a bad spec ends every rank with the same error.
std::optional<SizeSpec> load_size_spec(const std::string& path, const Comm& comm);

// Runs a tool: `options` declares its flags, `body` does the work. Returns the exit status.
int run_tool(int argc, char** argv, const ToolInfo& info, const std::function<void(CLI::App&)>& options,
             const std::function<void(ToolRun&)>& body);

enum class MeshOutput { Pvtu, Cgns };

// Before any work: throws CollectiveError unless every file the run will write (the .pvtu
// `mesh_output` and one piece per rank, or the one .cgns file, if not empty; `stats`, if not
// empty) is distinct from every input (and the pieces of an input .pvtu) and from each other,
// is not a directory, and lies in a folder that exists and is writable; the mesh output must
// end in .pvtu (or .cgns).
void check_outputs(const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& mesh_output,
                   const std::filesystem::path& stats, const Comm& comm, MeshOutput kind = MeshOutput::Pvtu);

// ", patches 1=farfield 2=wing" from the mesh's PatchNames, for a summary line; "" without.
std::string patch_list(const Mesh& mesh);


}  // namespace remesh
