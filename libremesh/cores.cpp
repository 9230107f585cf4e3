#include "cores.hpp"

#include <sched.h>

#include <algorithm>
#include <cmath>

namespace remesh {

namespace {

cpu_set_t affinity() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0 || CPU_COUNT(&set) == 0) {
    CPU_ZERO(&set);
    CPU_SET(0, &set);
  }
  return set;
}

// The ranks of `comm` that share memory with this one, freed at the end of the scope.
class NodeComm {
 public:
  explicit NodeComm(const Comm& comm) {
    MPI_Comm_split_type(comm.raw(), MPI_COMM_TYPE_SHARED, comm.rank(), MPI_INFO_NULL, &node_);
  }
  ~NodeComm() { MPI_Comm_free(&node_); }
  NodeComm(const NodeComm&) = delete;
  NodeComm& operator=(const NodeComm&) = delete;
  MPI_Comm raw() const { return node_; }

 private:
  MPI_Comm node_ = MPI_COMM_NULL;
};

}  // namespace

int own_cores() {
  const cpu_set_t set = affinity();
  return CPU_COUNT(&set);
}

int threads_for_work(const Comm& comm, std::int64_t work) {
  const NodeComm node(comm);
  const cpu_set_t own = affinity();
  cpu_set_t all;
  MPI_Allreduce(&own, &all, static_cast<int>(sizeof(cpu_set_t)), MPI_UNSIGNED_CHAR, MPI_BOR, node.raw());
  work = std::max<std::int64_t>(work, 0);
  std::int64_t node_work = 0;
  MPI_Allreduce(&work, &node_work, 1, MPI_INT64_T, MPI_SUM, node.raw());
  if (work == 0) return 1;
  const double share = CPU_COUNT(&all) * static_cast<double>(work) / static_cast<double>(node_work);
  return std::clamp(static_cast<int>(std::lround(share)), 1, CPU_COUNT(&own));
}

}  // namespace remesh
