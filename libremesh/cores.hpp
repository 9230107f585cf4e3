#pragma once
// How many threads a rank runs: the cores of its node (the ranks that share its memory) that
// those ranks may run on, shared out by the work each of them has. A rank done with its own
// work waits without holding its core (Comm::wait_for_all), so a rank with most of the node's
// work can use the others' cores; ranks bound to one core each get one thread.
#include <cstdint>

#include "comm.hpp"

namespace remesh {

// The cores this process may run on (its affinity mask), at least 1.
int own_cores();

// Collective over `comm`: threads for this rank's `work` (any unit, >= 0): the number of
// cores in the union of its node's ranks' affinity masks, times its share of the node's work,
// rounded, at least 1 and at most own_cores(); 1 for a rank without work.
int threads_for_work(const Comm& comm, std::int64_t work);

}  // namespace remesh
