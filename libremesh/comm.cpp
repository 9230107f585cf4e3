#include "comm.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <thread>

namespace remesh {

MpiSession::MpiSession(int& argc, char**& argv) { MPI_Init(&argc, &argv); }

MpiSession::~MpiSession() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

Comm::Comm(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

void Comm::barrier() const { MPI_Barrier(comm_); }

MPI_Comm PrivateComm::duplicate(const Comm& comm) {
  MPI_Comm out;
  MPI_Comm_dup(comm.raw(), &out);
  return out;
}

PrivateComm::PrivateComm(const Comm& comm) : raw_(duplicate(comm)), comm_(raw_) {}

PrivateComm::~PrivateComm() { MPI_Comm_free(&raw_); }

void Comm::wait_for_all() const {
  MPI_Request request;
  MPI_Ibarrier(comm_, &request);
  int done = 0;
  // Ranks usually arrive together: poll for a moment before sleeping between polls. A long
  // wait (a rank idle while another fills) sleeps longer, up to a millisecond, so that on a
  // loaded node it does not hold a core through its polls either.
  auto pause = std::chrono::microseconds(200);
  for (int polls = 0; !done; ++polls) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (!done && polls > 1000) {
      std::this_thread::sleep_for(pause);
      pause = std::min(2 * pause, std::chrono::microseconds(1000));
    }
  }
}

std::int64_t Comm::exclusive_scan(std::int64_t value) const {
  std::int64_t out = 0;
  MPI_Exscan(&value, &out, 1, MPI_INT64_T, MPI_SUM, comm_);
  return rank_ == 0 ? 0 : out;
}

std::vector<std::int64_t> Comm::allgather(std::int64_t value) const {
  std::vector<std::int64_t> out(size_);
  MPI_Allgather(&value, 1, MPI_INT64_T, out.data(), 1, MPI_INT64_T, comm_);
  return out;
}

std::string Comm::broadcast(const std::string& text, int root) const {
  std::int64_t length = rank_ == root ? static_cast<std::int64_t>(text.size()) : 0;
  MPI_Bcast(&length, 1, MPI_INT64_T, root, comm_);
  std::string out = rank_ == root ? text : std::string(static_cast<std::size_t>(length), '\0');
  if (length > 0) MPI_Bcast(out.data(), static_cast<int>(length), MPI_CHAR, root, comm_);
  return out;
}

void Comm::raise_if_any(const std::string& local_error) const {
  const int first = min(local_error.empty() ? size_ : rank_);
  if (first == size_) return;
  throw CollectiveError(broadcast(local_error, first));
}

std::vector<std::size_t> Comm::exchange_counts(const std::vector<std::size_t>& send_counts) const {
  std::vector<std::uint64_t> sc(send_counts.begin(), send_counts.end()), rc(size_);
  MPI_Alltoall(sc.data(), 1, MPI_UINT64_T, rc.data(), 1, MPI_UINT64_T, comm_);
  return {rc.begin(), rc.end()};
}

void Comm::exchange_bytes(const std::vector<const std::byte*>& send, const std::vector<std::size_t>& send_counts,
                          const std::vector<std::byte*>& recv, const std::vector<std::size_t>& recv_counts) const {
  constexpr std::size_t chunk = std::size_t{1} << 30;
  std::vector<MPI_Request> requests;
  for (int r = 0; r < size_; ++r)
    for (std::size_t at = 0; at < recv_counts[r]; at += chunk) {
      const int n = static_cast<int>(std::min(chunk, recv_counts[r] - at));
      requests.emplace_back();
      MPI_Irecv(recv[r] + at, n, MPI_BYTE, r, 7001, comm_, &requests.back());
    }
  for (int k = 0; k < size_; ++k) {
    const int r = (rank_ + k) % size_;  // staggered, so rank 0 is not everyone's first target
    for (std::size_t at = 0; at < send_counts[r]; at += chunk) {
      const int n = static_cast<int>(std::min(chunk, send_counts[r] - at));
      requests.emplace_back();
      MPI_Isend(send[r] + at, n, MPI_BYTE, r, 7001, comm_, &requests.back());
    }
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
}

}  // namespace remesh
