#pragma once
// Gmsh keeps one global state per process: this scope initialises it quietly (no terminal
// output, one thread, messages kept for error reports) and finalises it when the last scope
// ends, so scopes may nest (reading a .msh while a hole filler holds a session). Include only
// from the translation units that call Gmsh.
#include <gmsh.h>

#include <string>
#include <vector>

namespace remesh {

class GmshSession {
 public:
  GmshSession() {
    if (open_++ > 0) return;
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::logger::start();
  }
  ~GmshSession() {
    if (--open_ > 0) return;
    try {
      gmsh::logger::stop();
      gmsh::finalize();
    } catch (...) {  // Gmsh throws strings; a destructor must not
    }
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

  // The last error Gmsh logged, or "".
  static std::string last_error() {
    std::string last;
    gmsh::logger::getLastError(last);
    return last;
  }

  // Gmsh 4.8 throws from inside its mesher by default (General.AbortOnError = 2), which leaves
  // its busy flag set: every later generate() or optimize() of the process then returns at once
  // with "I'm busy! Ask me that later..." and no mesh (after one "HXT 3D mesh failed", the
  // Delaunay retry and every enlargement of that hole "made no tets"). Meshing with
  // errors only logged lets Gmsh unwind; the caller asks first_error() after each call.
  static void log_errors_instead_of_throwing() { gmsh::option::setNumber("General.AbortOnError", 1); }
  static void clear_log() {
    gmsh::logger::stop();
    gmsh::logger::start();
  }
  // Models that outlive a hole fill (a Geometry's): while there is one, a fill throws away its
  // own model only, else all of Gmsh's state (gmsh::clear), as fills always did: the
  // separation varies too much from run to run to tell whether that matters, so the path
  // without a CAD keeps the state handling it was measured with.
  static void keep_model(bool kept) { kept_models_ += kept ? 1 : -1; }
  static bool models_kept() { return kept_models_ > 0; }
  // The first error logged since clear_log(), or "".
  static std::string first_error() {
    std::vector<std::string> log;
    gmsh::logger::get(log);
    for (const auto& line : log)
      if (line.rfind("Error", 0) == 0) {  // "Error: what"
        const auto colon = line.find(": ");
        return colon == std::string::npos ? line : line.substr(colon + 2);
      }
    return "";
  }

 private:
  static inline int open_ = 0;  // sessions alive in this process (Gmsh is not thread-safe anyway)
  static inline int kept_models_ = 0;
};

}  // namespace remesh
