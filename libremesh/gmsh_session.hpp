#pragma once
// Gmsh keeps one global state per process: this scope initialises it quietly (no terminal
// output, one thread, messages kept for error reports) and finalises it when the last scope
// ends, so scopes may nest (reading a .msh while a hole filler holds a session). Include only
// from the translation units that call Gmsh.
#include <gmsh.h>

#include <string>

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

 private:
  static inline int open_ = 0;  // sessions alive in this process (Gmsh is not thread-safe anyway)
};

}  // namespace remesh
