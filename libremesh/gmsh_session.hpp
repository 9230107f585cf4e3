#pragma once
// Gmsh keeps one global state per process: this scope initialises it quietly (no terminal
// output, one thread, messages kept for error reports) and always finalises it. Include only
// from the translation units that call Gmsh.
#include <gmsh.h>

#include <string>

namespace remesh {

class GmshSession {
 public:
  GmshSession() {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::logger::start();
  }
  ~GmshSession() {
    gmsh::logger::stop();
    gmsh::finalize();
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

  // The last error Gmsh logged, or "".
  static std::string last_error() {
    std::string last;
    gmsh::logger::getLastError(last);
    return last;
  }
};

}  // namespace remesh
