// One Catch2 runner for every test, serial and [Parallel]; CTest launches it under
// mpiexec.mpich with 1, 2 and 3 ranks. Every rank runs every case; the run fails if any rank
// fails, and all ranks agree on the exit status.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <mpi.h>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  Catch::Session session;
  int status = session.applyCommandLine(argc, argv);
  if (status == 0) {
    // Ranks other than 0 report only failures, so the log stays readable.
    if (rank != 0 && session.configData().reporterName.empty()) session.configData().reporterName = "compact";
    status = session.run();
  }
  int worst = 0;
  MPI_Allreduce(&status, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return worst;
}
